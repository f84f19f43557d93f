// `dock6d batch`: child processes, J at a time; see batch.hpp.
#include "app/batch.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>

#include "app/interrupt_guard.hpp"

namespace dock6d::tools {
namespace {

namespace fs = std::filesystem;

std::string duration_text(double s) {
  if (!std::isfinite(s) || s < 0) return "--";
  const long t = std::lround(s);
  if (t >= 3600) return fmt::format("{}h{:02}m", t / 3600, (t / 60) % 60);
  if (t >= 60) return fmt::format("{}m{:02}s", t / 60, t % 60);
  return fmt::format("{}s", t);
}

RunSummary error_summary(const BatchOptions& options, const BatchJob& job,
                         const std::string& reason, const std::string& message) {
  RunSummary s;
  s.mission = options.mission;
  s.scenario = job.scenario;
  s.category = job.category;
  s.setting = job.setting;
  s.seed = job.seed;
  s.status = "error";
  s.failure_reason = reason;
  s.failure_message = message;
  return s;
}

// Reads what the child wrote; a missing or unreadable summary is an error.
RunSummary collect(const BatchOptions& options, const BatchJob& job, int wait_status, double wall_s,
                   bool interrupted) {
  RunSummary s;
  const std::string summary = (fs::path(job.out_dir) / "summary.json").string();
  std::string why;
  if (WIFSIGNALED(wait_status)) {
    why = fmt::format("the run was killed by signal {} ({})", WTERMSIG(wait_status),
                      strsignal(WTERMSIG(wait_status)));
  } else if (WIFEXITED(wait_status) && WEXITSTATUS(wait_status) > 1) {
    why = fmt::format("the run exited {} (see {}/run.log)", WEXITSTATUS(wait_status), job.out_dir);
  }
  if (fs::exists(summary)) {
    try {
      s = read_summary_json(summary);
    } catch (const std::exception& e) {
      return error_summary(options, job, "bad_summary", e.what());
    }
    // Trust the job for the identity columns (the child may not know the category).
    s.scenario = job.scenario;
    s.category = job.category;
    s.setting = job.setting;
    s.seed = job.seed;
    if (s.wall_time_s <= 0) s.wall_time_s = wall_s;
    if (!why.empty() && s.status == "success") {
      s.status = "error";
      s.failure_reason = "crashed";
      s.failure_message = why;
    }
    if (interrupted) s.interrupted = true;
    return s;
  }
  if (interrupted) return error_summary(options, job, "interrupted", "the batch was interrupted");
  s = error_summary(options, job, WIFSIGNALED(wait_status) ? "crashed" : "no_summary",
                    why.empty() ? "the run wrote no summary.json" : why);
  s.wall_time_s = wall_s;
  return s;
}

pid_t spawn(const std::vector<std::string>& argv, const std::string& log_path) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    // Child: default signal handling, output into the run's log.
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
    const int fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
      ::close(fd);
    }
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) {
      dup2(devnull, STDIN_FILENO);
      ::close(devnull);
    }
    execv(args[0], args.data());
    _exit(127);
  }
  return pid;
}

}  // namespace

std::string run_dir_name(const std::string& scenario, std::uint64_t seed) {
  std::string name;
  for (char c : scenario) {
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '.';
    name += ok ? c : '_';
  }
  return fmt::format("{}_{}", name, seed);
}

namespace {

int runs_of(const Scenario& s, const BatchOptions& options) {
  return options.runs > 0 ? options.runs : s.runs;
}

std::uint64_t seed_stride(const ScenarioFile& file, const BatchOptions& options) {
  std::uint64_t stride = 1;
  for (const auto& s : file.scenarios)
    stride = std::max<std::uint64_t>(stride, static_cast<std::uint64_t>(runs_of(s, options)));
  return stride;
}

}  // namespace

std::string seed_base_overflow(const ScenarioFile& file, const BatchOptions& options) {
  if (!options.seed_base || file.scenarios.empty()) return "";
  const std::uint64_t span = seed_stride(file, options) * file.scenarios.size();
  if (*options.seed_base <= std::numeric_limits<std::uint64_t>::max() - span) return "";
  return fmt::format("--seed-base {}: {} rows of up to {} runs would pass seed {}",
                     *options.seed_base, file.scenarios.size(), seed_stride(file, options),
                     std::numeric_limits<std::uint64_t>::max());
}

std::vector<BatchJob> plan_batch(const ScenarioFile& file, const BatchOptions& options) {
  std::vector<BatchJob> jobs;
  const std::uint64_t stride = seed_stride(file, options);
  for (std::size_t i = 0; i < file.scenarios.size(); ++i) {
    const Scenario& s = file.scenarios[i];
    const int runs = runs_of(s, options);
    const std::uint64_t first = options.seed_base ? *options.seed_base + i * stride : s.seed;
    for (int k = 0; k < runs; ++k) {
      BatchJob j;
      j.scenario_index = i;
      j.scenario = s.name;
      j.category = s.category;
      j.setting = s.setting;
      j.seed = first + static_cast<std::uint64_t>(k);
      j.out_dir = (fs::path(options.out_dir) / "runs" / run_dir_name(s.name, j.seed)).string();
      jobs.push_back(std::move(j));
    }
  }
  return jobs;
}

std::string development_seed_warning(const ScenarioFile& file, const std::vector<BatchJob>& jobs) {
  for (const BatchJob& j : jobs) {
    bool used = j.seed >= 1001 && j.seed <= 9100;
    for (const auto& s : file.scenarios)
      used = used || (j.seed >= s.seed && j.seed < s.seed + static_cast<std::uint64_t>(s.runs));
    if (used)
      return fmt::format(
          "{} seed {} is a development seed (1001..9100 and the rows' own seeds; "
          "docs/results.md): this is not a held-out evaluation",
          j.scenario, j.seed);
  }
  return "";
}

std::vector<std::string> child_argv(const BatchOptions& options, const BatchJob& job) {
  std::vector<std::string> argv = {options.executable,
                                   "run",
                                   options.mission,
                                   "--scenario",
                                   options.scenarios_file + "#" + job.scenario,
                                   "--seed",
                                   std::to_string(job.seed),
                                   "--out",
                                   job.out_dir};
  argv.insert(argv.end(), options.extra_run_args.begin(), options.extra_run_args.end());
  return argv;
}

std::vector<RunSummary> run_batch(
    const std::vector<BatchJob>& jobs, const BatchOptions& options,
    const std::function<void(std::size_t, std::size_t, const RunSummary&)>& on_done) {
  const InterruptGuard interrupt;  // stops new jobs; the running ones get SIGTERM

  using Clock = std::chrono::steady_clock;
  struct Running {
    std::size_t index;
    Clock::time_point start;
  };
  std::vector<RunSummary> results(jobs.size());
  std::vector<bool> done_flags(jobs.size(), false);
  std::map<pid_t, Running> running;
  std::size_t next = 0, done = 0;
  bool forwarded = false;
  const int jobs_at_once = std::max(1, options.jobs);

  while (done < jobs.size()) {
    while (!interrupt.requested() && next < jobs.size() &&
           static_cast<int>(running.size()) < jobs_at_once) {
      const BatchJob& job = jobs[next];
      std::error_code ec;
      fs::remove_all(job.out_dir, ec);  // a stale summary must not be mistaken for this run's
      fs::create_directories(job.out_dir, ec);
      const pid_t pid =
          spawn(child_argv(options, job), (fs::path(job.out_dir) / "run.log").string());
      if (pid < 0) {
        results[next] = error_summary(options, job, "spawn_failed", std::strerror(errno));
        done_flags[next] = true;
        ++done;
        if (on_done) on_done(done, jobs.size(), results[next]);
      } else {
        running[pid] = {next, Clock::now()};
      }
      ++next;
    }
    if (interrupt.requested() && !forwarded) {
      for (const auto& [pid, r] : running) kill(pid, SIGTERM);
      forwarded = true;
    }
    if (running.empty()) break;  // stopped: nothing left to wait for
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      break;
    }
    auto it = running.find(pid);
    if (it == running.end()) continue;
    const std::size_t i = it->second.index;
    const double wall = std::chrono::duration<double>(Clock::now() - it->second.start).count();
    running.erase(it);
    results[i] = collect(options, jobs[i], status, wall, interrupt.requested());
    done_flags[i] = true;
    ++done;
    if (on_done) on_done(done, jobs.size(), results[i]);
  }
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    if (!done_flags[i])
      results[i] =
          error_summary(options, jobs[i], "interrupted", "not run: the batch was interrupted");
  }
  return results;
}

std::string progress_line(std::size_t done, std::size_t total, int ok, int failed, double elapsed_s,
                          int width) {
  const double frac = total ? static_cast<double>(done) / static_cast<double>(total) : 1.0;
  const int filled = static_cast<int>(std::floor(frac * width));
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar += std::string(static_cast<std::size_t>(width - filled), '-');
  const double eta =
      done ? elapsed_s / static_cast<double>(done) * static_cast<double>(total - done) : -1;
  return fmt::format("[{}] {:>{}}/{}  ok {}  fail {}  elapsed {}  ETA {}", bar, done,
                     std::to_string(total).size(), total, ok, failed, duration_text(elapsed_s),
                     done == total ? "0s" : duration_text(eta));
}

int batch_main(const BatchOptions& options) {
  ScenarioFile file;
  try {
    file = load_scenario_file(options.scenarios_file);
  } catch (const ScenarioError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  if (!fs::exists(options.mission)) {
    std::cerr << options.mission
              << ":1:1: cannot read the mission file (expected a readable YAML file)\n";
    return 2;
  }
  if (const std::string overflow = seed_base_overflow(file, options); !overflow.empty()) {
    std::cerr << "dock6d batch: " << overflow << "\n";
    return 2;
  }
  const std::vector<BatchJob> jobs = plan_batch(file, options);
  if (options.seed_base) {
    if (const std::string w = development_seed_warning(file, jobs); !w.empty())
      std::cerr << "dock6d batch: warning: " << w << "\n";
  }
  std::error_code ec;
  fs::create_directories(fs::path(options.out_dir) / "runs", ec);
  if (ec) {
    std::cerr << "dock6d batch: cannot create " << options.out_dir << ": " << ec.message() << "\n";
    return 2;
  }
  const auto start = std::chrono::steady_clock::now();
  int ok = 0, failed = 0;
  auto report = [&](std::size_t done, std::size_t total, const RunSummary& last) {
    (last.status == "success" ? ok : failed) += 1;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (options.progress) {
      std::cout << "\r" << progress_line(done, total, ok, failed, elapsed) << std::flush;
    } else if (last.status != "success") {
      std::cout << fmt::format("{} seed {}: {} {}\n", last.scenario, last.seed, last.status,
                               last.failure_reason);
    }
  };
  const std::vector<RunSummary> results = run_batch(jobs, options, report);
  if (options.progress) std::cout << "\n";
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  const std::string csv = (fs::path(options.out_dir) / "results.csv").string();
  const std::string md = (fs::path(options.out_dir) / "summary.md").string();
  write_results_csv(csv, results);
  {
    std::ofstream out(md);
    out << summary_markdown("Table I: " + fs::path(options.mission).filename().string() + " on " +
                                fs::path(options.scenarios_file).filename().string(),
                            options.command_line, results)
        << fmt::format("\n{} runs, {} at a time, wall time {:.1f} s.\n", results.size(),
                       options.jobs, wall);
  }
  int successes = 0, interrupted = 0;
  for (const auto& r : results) {
    successes += r.status == "success";
    interrupted += r.failure_reason == "interrupted";
  }
  std::cout << fmt::format(
      "dock6d batch: {}/{} runs succeeded ({:.1f} %), wall time {:.1f} s; {} and {}\n", successes,
      results.size(), results.empty() ? 0.0 : 100.0 * successes / results.size(), wall, csv, md);
  if (interrupted)
    std::cout << "dock6d batch: interrupted, " << interrupted << " runs not finished\n";
  return successes == static_cast<int>(results.size()) ? 0 : 1;
}

}  // namespace dock6d::tools
