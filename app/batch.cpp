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
#include <iterator>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <tuple>

#include "app/faults.hpp"
#include "app/interrupt_guard.hpp"
#include "app/provenance.hpp"
#include "world/io/yaml_reader.hpp"
#include "world/sim/world_options.hpp"

namespace dock6d::tools {
namespace {

namespace fs = std::filesystem;

// FNV-1a 64 of a file's bytes as 16 hex digits; "" when it cannot be read.
std::string file_hash(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  std::uint64_t h = 1469598103934665603ull;
  for (std::istreambuf_iterator<char> it(in), end; it != end; ++it) {
    h ^= static_cast<unsigned char>(*it);
    h *= 1099511628211ull;
  }
  return fmt::format("{:016x}", h);
}

// The files every run reads when it starts, with their hashes at the batch's
// start: the mission, the scenario file and the world file (--world among
// the run options, or the default world). A batch is of one mission: when
// one of them changes under it (an edit, a checkout, a merge into the
// working tree), no new run starts, since it would run something else.
struct InputFile {
  std::string what, path, hash;
};

std::vector<InputFile> batch_inputs(const BatchOptions& options) {
  std::string world = world::sim::default_world_path();
  for (std::size_t i = 0; i + 1 < options.extra_run_args.size(); ++i)
    if (options.extra_run_args[i] == "--world") world = options.extra_run_args[i + 1];
  std::vector<InputFile> files = {{"the mission file", options.mission, ""},
                                  {"the scenario file", options.scenarios_file, ""},
                                  {"the world file", world, ""}};
  for (auto& f : files) f.hash = file_hash(f.path);
  return files;
}

// What changed since the start ("" when nothing did).
std::string changed_input(const std::vector<InputFile>& files) {
  for (const auto& f : files) {
    const std::string now = file_hash(f.path);
    if (now != f.hash)
      return fmt::format("{} {} changed under the batch (hash {}, now {})", f.what, f.path,
                         f.hash.empty() ? "none" : f.hash, now.empty() ? "unreadable" : now);
  }
  return "";
}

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
  s.faults_file = job.faults_file;
  s.scenario = job.scenario;
  s.category = job.category;
  s.setting = job.setting;
  s.seed = job.seed;
  s.status = "error";
  s.failure_reason = reason;
  s.failure_message = message;
  return s;
}

// The identity columns come from the job (the child may not know the category).
RunSummary as_batch_row(RunSummary s, const BatchJob& job) {
  if (!job.faults_file.empty()) s.faults_file = job.faults_file;
  s.scenario = job.scenario;
  s.category = job.category;
  s.setting = job.setting;
  s.seed = job.seed;
  return s;
}

// A signal that ends a process from outside (a user, a scheduler, the OOM
// killer), not a fault of the program's own.
bool is_stop_signal(int sig) {
  return sig == SIGKILL || sig == SIGTERM || sig == SIGINT || sig == SIGHUP;
}

// Reads what the child wrote; a missing or unreadable summary is an error.
// Runs that did not end on their own are `error` whatever their summary
// says: `interrupted` when the batch stopped them (`stopped_by_batch`: it
// sent them SIGTERM; --resume runs them again, since a run stopped late,
// in the evaluator's hold, may not know it was cut short), `killed` when a
// stop signal from outside ended the run (caught, so that it wrote an
// interrupted summary, or not), `crashed` for any other signal or an exit
// code a run does not give.
RunSummary collect(const BatchOptions& options, const BatchJob& job, int wait_status, double wall_s,
                   bool stopped_by_batch) {
  const std::string summary = (fs::path(job.out_dir) / "summary.json").string();
  std::string why;
  const bool signaled = WIFSIGNALED(wait_status);
  if (signaled) {
    why = fmt::format("the run was killed by signal {} ({})", WTERMSIG(wait_status),
                      strsignal(WTERMSIG(wait_status)));
  } else if (WIFEXITED(wait_status) && WEXITSTATUS(wait_status) > 1) {
    why = fmt::format("the run exited {} (see {}/run.log)", WEXITSTATUS(wait_status), job.out_dir);
  }
  const char* signal_reason =
      signaled && is_stop_signal(WTERMSIG(wait_status)) ? "killed" : "crashed";
  if (fs::exists(summary)) {
    RunSummary s;
    try {
      s = as_batch_row(read_summary_json(summary), job);
    } catch (const std::exception& e) {
      return error_summary(options, job, "bad_summary", e.what());
    }
    if (s.wall_time_s <= 0) s.wall_time_s = wall_s;
    if (stopped_by_batch) {
      s.status = "error";
      s.failure_reason = "interrupted";
      s.failure_message = "the batch was interrupted";
      s.interrupted = true;
    } else if (s.interrupted) {
      s.status = "error";
      s.failure_reason = "killed";
      s.failure_message = "the run was stopped by a signal" + (why.empty() ? "" : ": " + why);
    } else if (!why.empty() && (signaled || s.status != "error")) {
      s.status = "error";
      s.failure_reason = signaled ? signal_reason : "crashed";
      s.failure_message = why;
    }
    return s;
  }
  if (stopped_by_batch)
    return error_summary(options, job, "interrupted", "the batch was interrupted");
  RunSummary s = error_summary(options, job, signaled ? signal_reason : "no_summary",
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

std::vector<std::string> fault_matrix_files(const std::string& dir) {
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file() && e.path().extension() == ".yaml") files.push_back(e.path().string());
  if (ec) throw std::runtime_error(dir + ": cannot read the fault folder: " + ec.message());
  std::sort(files.begin(), files.end());
  if (files.empty())
    throw std::runtime_error(dir + ": no fault files (expected *.yaml files with faults: [...])");
  return files;
}

std::string unknown_rows(const ScenarioFile& file, const BatchOptions& options) {
  std::vector<std::string> names;
  for (const auto& s : file.scenarios) names.push_back(s.name);
  for (const std::string& r : options.rows)
    if (std::find(names.begin(), names.end(), r) == names.end())
      return fmt::format("no row '{}' in {} (expected {}{})", r, options.scenarios_file,
                         world::io::one_of(names), world::io::did_you_mean_hint(r, names));
  return "";
}

std::vector<BatchJob> plan_batch(const ScenarioFile& file, const BatchOptions& options) {
  std::vector<BatchJob> jobs;
  const std::uint64_t stride = seed_stride(file, options);
  const std::vector<std::string> no_matrix = {""};
  for (const std::string& faults : options.fault_files.empty() ? no_matrix : options.fault_files)
    for (std::size_t i = 0; i < file.scenarios.size(); ++i) {
      const Scenario& s = file.scenarios[i];
      if (!options.rows.empty() &&
          std::find(options.rows.begin(), options.rows.end(), s.name) == options.rows.end())
        continue;
      const int runs = runs_of(s, options);
      const std::uint64_t first = options.seed_base ? *options.seed_base + i * stride : s.seed;
      for (int k = 0; k < runs; ++k) {
        BatchJob j;
        j.index = jobs.size();
        j.scenario_index = i;
        j.scenario = s.name;
        j.category = s.category;
        j.setting = s.setting;
        j.seed = first + static_cast<std::uint64_t>(k);
        j.faults_file = faults;
        const fs::path runs = fs::path(options.out_dir) / "runs";
        j.out_dir = ((faults.empty() ? runs : runs / fs::path(faults).stem()) /
                     run_dir_name(s.name, j.seed))
                        .string();
        jobs.push_back(std::move(j));
      }
    }
  return jobs;
}

std::optional<BatchShard> parse_shard(const std::string& text, std::string* error) {
  const auto fail = [&](const std::string& why) -> std::optional<BatchShard> {
    if (error) *error = fmt::format("'{}': {}", text, why);
    return std::nullopt;
  };
  const std::size_t slash = text.find('/');
  if (slash == std::string::npos) return fail("expected K/N, e.g. 2/10");
  const std::string k = text.substr(0, slash), n = text.substr(slash + 1);
  const auto whole = [](const std::string& d) {
    return !d.empty() && d.size() <= 9 && d.find_first_not_of("0123456789") == std::string::npos;
  };
  if (!whole(k) || !whole(n)) return fail("K and N must be whole numbers (K/N, e.g. 2/10)");
  BatchShard shard{std::stoi(k), std::stoi(n)};
  if (shard.count < 1) return fail("N must be at least 1");
  if (shard.index < 1 || shard.index > shard.count) return fail("K must be from 1 to N");
  return shard;
}

std::vector<BatchJob> shard_jobs(const std::vector<BatchJob>& plan, BatchShard shard) {
  std::vector<BatchJob> out;
  for (std::size_t i = static_cast<std::size_t>(shard.index - 1); i < plan.size();
       i += static_cast<std::size_t>(shard.count))
    out.push_back(plan[i]);
  return out;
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
  if (!job.faults_file.empty()) argv.insert(argv.end(), {"--faults", job.faults_file});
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
    bool stopped = false;  // sent SIGTERM by the batch
  };
  std::vector<RunSummary> results(jobs.size());
  std::vector<bool> done_flags(jobs.size(), false);
  std::map<pid_t, Running> running;
  std::size_t next = 0, done = 0;
  bool forwarded = false;
  const int jobs_at_once = std::max(1, options.jobs);
  const std::vector<InputFile> inputs = batch_inputs(options);
  std::string changed;  // why no new run starts, when an input changed

  while (done < jobs.size()) {
    while (!interrupt.requested() && changed.empty() && next < jobs.size() &&
           static_cast<int>(running.size()) < jobs_at_once) {
      if (changed = changed_input(inputs); !changed.empty()) {
        std::cerr << "dock6d batch: " << changed
                  << ": no new run starts (the runs going finish); restore it and run the same "
                     "command with --resume\n";
        break;
      }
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
      for (auto& [pid, r] : running) {
        kill(pid, SIGTERM);
        r.stopped = true;
      }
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
    const bool stopped = it->second.stopped;
    running.erase(it);
    results[i] = collect(options, jobs[i], status, wall, stopped);
    done_flags[i] = true;
    ++done;
    if (on_done) on_done(done, jobs.size(), results[i]);
  }
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    if (!done_flags[i])
      results[i] = error_summary(
          options, jobs[i], "interrupted",
          changed.empty() ? "not run: the batch was interrupted" : "not run: " + changed);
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

namespace {

// Writes a file whole or not at all (a temporary renamed into place), so a
// batch stopped while writing leaves the previous version.
void write_atomically(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
    out << text;
    if (!out.flush()) throw std::runtime_error("cannot write " + tmp.string());
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("cannot write " + path.string() + ": " + ec.message());
}

std::string shard_text(const std::optional<BatchShard>& shard) {
  return shard ? fmt::format("{}/{}", shard->index, shard->count) : "";
}

// results.csv, results.jsonl and summary.md of `runs` into dir.
void write_batch_results(const fs::path& dir, const BatchRecord& record, const std::string& command,
                         const std::vector<RunSummary>& runs, double wall_s) {
  std::string csv = results_csv_header() + "\n", jsonl;
  for (const RunSummary& r : runs) {
    csv += results_csv_row(r) + "\n";
    jsonl += summary_json_line(r) + "\n";
  }
  write_atomically(dir / "results.csv", csv);
  write_atomically(dir / "results.jsonl", jsonl);
  write_atomically(
      dir / "summary.md",
      summary_markdown(record.title, command, runs) +
          (record.fault_files.empty() ? ""
                                      : "\n" + fault_matrix_markdown(record.fault_files, runs)) +
          fmt::format("\n{} runs, {} at a time, wall time {:.1f} s.\n", runs.size(), record.jobs,
                      wall_s));
}

}  // namespace

std::string fault_matrix_markdown(const std::vector<std::string>& fault_files,
                                  const std::vector<RunSummary>& runs) {
  struct Row {
    std::string kinds = "?";
    FaultExpectation expect;
    int runs = 0, docked = 0, unsafe = 0, errors = 0, met = 0;
    std::map<std::string, int> stops;  // failure reason -> runs
    double longest_s = 0;
  };
  std::vector<Row> rows(fault_files.size());
  for (std::size_t i = 0; i < fault_files.size(); ++i) {
    try {
      const FaultPlan plan = load_fault_plan(fault_files[i]);
      std::vector<std::string> kinds;
      for (const Fault& f : plan.faults)
        if (std::find(kinds.begin(), kinds.end(), f.type) == kinds.end()) kinds.push_back(f.type);
      rows[i].kinds.clear();
      for (const auto& k : kinds) rows[i].kinds += (rows[i].kinds.empty() ? "" : ", ") + k;
      rows[i].expect = plan.expect;
    } catch (const std::exception&) {
      // Unreadable now: its runs still count, its kinds and expectation show "?".
    }
  }
  for (const RunSummary& r : runs) {
    const auto it = std::find(fault_files.begin(), fault_files.end(), r.faults_file);
    if (it == fault_files.end()) continue;
    Row& row = rows[static_cast<std::size_t>(it - fault_files.begin())];
    ++row.runs;
    row.longest_s = std::max(row.longest_s, r.sim_time_s);
    if (r.status == "error") {
      ++row.errors;
    } else if (r.unsafe) {
      ++row.unsafe;
    } else if (r.status == "success") {
      ++row.docked;
    } else {
      ++row.stops[r.failure_reason.empty() ? "failure" : r.failure_reason];
    }
    if (r.status != "error" && !r.unsafe &&
        row.expect.met_by(r.status, r.failure_reason, r.sim_time_s))
      ++row.met;
  }
  std::string md =
      "## Fault matrix\n\n"
      "Outcome of each run, judged from ground truth: docked (lifted and held), a safe stop "
      "with its failure reason, unsafe (the evaluator's unsafe verdict: unsafe_reasons in "
      "results.csv) or error.\n\n"
      "| fault file | kinds | runs | docked | safe stop (reason: runs) | unsafe | error | "
      "longest run (s) | expected | met |\n"
      "|---|---|---:|---:|---|---:|---:|---:|---|---:|\n";
  int recoverable = 0, recovered = 0, stopping = 0, stopped_right = 0, unsafe = 0, errors = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    std::string stops;
    for (const auto& [reason, n] : r.stops)
      stops += fmt::format("{}{}: {}", stops.empty() ? "" : ", ", reason, n);
    const std::string expected = r.expect.outcome.empty() ? "-" : r.expect.text();
    md += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {:.1f} | {} | {} |\n",
                      fs::path(fault_files[i]).stem().string(), r.kinds, r.runs, r.docked,
                      stops.empty() ? "-" : stops, r.unsafe, r.errors, r.longest_s, expected,
                      r.expect.outcome.empty() ? "-" : fmt::format("{}/{}", r.met, r.runs));
    unsafe += r.unsafe;
    errors += r.errors;
    if (r.expect.outcome == "docked") recoverable += r.runs, recovered += r.met;
    if (r.expect.outcome == "stopped") stopping += r.runs, stopped_right += r.met;
  }
  const auto pct = [](int a, int b) { return b ? 100.0 * a / b : 0.0; };
  md += fmt::format(
      "\nRecoverable faults (expect: docked): {}/{} docked ({:.1f} %; target >= 90 %). Faults "
      "expected to stop: {}/{} stopped with the expected reason in time. Unsafe runs: {}; errors "
      "(crash, hang, kill): {}.\n",
      recovered, recoverable, pct(recovered, recoverable), stopped_right, stopping, unsafe, errors);
  return md;
}

BatchRecord batch_record(const BatchOptions& options, std::size_t plan_runs,
                         const std::vector<BatchJob>& jobs) {
  BatchRecord r;
  r.mission = options.mission;
  r.mission_hash = file_hash(options.mission);
  r.scenarios_file = options.scenarios_file;
  r.scenarios_hash = file_hash(options.scenarios_file);
  r.runs = options.runs;
  r.seed_base = options.seed_base;
  r.run_args = options.extra_run_args;
  r.dock6d = version_line();
  r.plan_runs = plan_runs;
  r.shard = options.shard;
  r.jobs = std::max(1, options.jobs);
  r.command = options.command_line;
  r.title = "Table I: " + fs::path(options.mission).filename().string() + " on " +
            fs::path(options.scenarios_file).filename().string();
  r.fault_files = options.fault_files;
  for (const auto& f : options.fault_files) r.fault_hashes.push_back(file_hash(f));
  r.rows = options.rows;
  if (!r.fault_files.empty())
    r.title += ", fault matrix of " + fs::path(r.fault_files.front()).parent_path().string();
  for (const BatchJob& j : jobs)
    r.planned.push_back(
        {j.index, j.scenario, j.seed,
         fs::path(j.out_dir).lexically_relative(fs::path(options.out_dir)).string()});
  return r;
}

void write_batch_record(const std::string& path, const BatchRecord& r) {
  nlohmann::ordered_json j;
  j["mission"] = r.mission;
  j["mission_hash"] = r.mission_hash;
  j["scenarios_file"] = r.scenarios_file;
  j["scenarios_hash"] = r.scenarios_hash;
  j["runs"] = r.runs;
  j["seed_base"] = r.seed_base ? nlohmann::ordered_json(*r.seed_base) : nullptr;
  j["run_args"] = r.run_args;
  j["dock6d"] = r.dock6d;
  j["plan_runs"] = r.plan_runs;
  j["shard"] = r.shard ? nlohmann::ordered_json(shard_text(r.shard)) : nullptr;
  j["jobs"] = r.jobs;
  j["command"] = r.command;
  j["title"] = r.title;
  if (!r.fault_files.empty()) {
    j["fault_files"] = r.fault_files;
    j["fault_hashes"] = r.fault_hashes;
  }
  if (!r.rows.empty()) j["rows"] = r.rows;
  j["wall_time_s"] = r.wall_time_s ? nlohmann::ordered_json(*r.wall_time_s) : nullptr;
  nlohmann::ordered_json planned = nlohmann::ordered_json::array();
  for (const auto& p : r.planned)
    planned.push_back(
        {{"index", p.index}, {"scenario", p.scenario}, {"seed", p.seed}, {"dir", p.dir}});
  j["planned"] = planned;
  write_atomically(path, j.dump(2) + "\n");
}

BatchRecord read_batch_record(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": no such file (not a dock6d batch folder)");
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    BatchRecord r;
    r.mission = j.at("mission").get<std::string>();
    r.mission_hash = j.at("mission_hash").get<std::string>();
    r.scenarios_file = j.at("scenarios_file").get<std::string>();
    r.scenarios_hash = j.at("scenarios_hash").get<std::string>();
    r.runs = j.at("runs").get<int>();
    if (!j.at("seed_base").is_null()) r.seed_base = j.at("seed_base").get<std::uint64_t>();
    r.run_args = j.at("run_args").get<std::vector<std::string>>();
    r.dock6d = j.at("dock6d").get<std::string>();
    r.plan_runs = j.at("plan_runs").get<std::size_t>();
    if (!j.at("shard").is_null()) {
      std::string why;
      r.shard = parse_shard(j.at("shard").get<std::string>(), &why);
      if (!r.shard) throw std::runtime_error("shard " + why);
    }
    r.jobs = j.at("jobs").get<int>();
    r.command = j.at("command").get<std::string>();
    r.title = j.at("title").get<std::string>();
    if (j.contains("fault_files")) {
      r.fault_files = j.at("fault_files").get<std::vector<std::string>>();
      r.fault_hashes = j.at("fault_hashes").get<std::vector<std::string>>();
    }
    if (j.contains("rows")) r.rows = j.at("rows").get<std::vector<std::string>>();
    if (!j.at("wall_time_s").is_null()) r.wall_time_s = j.at("wall_time_s").get<double>();
    for (const auto& p : j.at("planned"))
      r.planned.push_back({p.at("index").get<std::size_t>(), p.at("scenario").get<std::string>(),
                           p.at("seed").get<std::uint64_t>(), p.at("dir").get<std::string>()});
    return r;
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path + ": malformed batch record: " + e.what());
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(path + ": malformed batch record: " + e.what());
  }
}

std::string same_batch(const BatchRecord& a, const BatchRecord& b) {
  std::vector<std::string> d;
  const auto differs = [&](bool same, const std::string& what, const std::string& x,
                           const std::string& y) {
    if (!same) d.push_back(fmt::format("{} differs ({} and {})", what, x, y));
  };
  differs(a.mission_hash == b.mission_hash, "the mission file",
          a.mission + " hash " + a.mission_hash, b.mission + " hash " + b.mission_hash);
  differs(a.scenarios_hash == b.scenarios_hash, "the scenario file",
          a.scenarios_file + " hash " + a.scenarios_hash,
          b.scenarios_file + " hash " + b.scenarios_hash);
  differs(a.runs == b.runs, "--runs", std::to_string(a.runs), std::to_string(b.runs));
  const auto base = [](const BatchRecord& r) {
    return r.seed_base ? std::to_string(*r.seed_base) : std::string("none");
  };
  differs(a.seed_base == b.seed_base, "--seed-base", base(a), base(b));
  const auto args = [](const BatchRecord& r) {
    std::string t;
    for (const auto& s : r.run_args) t += (t.empty() ? "" : " ") + s;
    return "'" + t + "'";
  };
  differs(a.run_args == b.run_args, "the options passed to every run", args(a), args(b));
  differs(a.dock6d == b.dock6d, "the dock6d build", a.dock6d, b.dock6d);
  const auto list = [](const std::vector<std::string>& v) {
    std::string t;
    for (const auto& s : v) t += (t.empty() ? "" : " ") + s;
    return "'" + t + "'";
  };
  differs(a.fault_files == b.fault_files, "the fault matrix", list(a.fault_files),
          list(b.fault_files));
  differs(a.fault_hashes == b.fault_hashes, "a fault file of the matrix", list(a.fault_hashes),
          list(b.fault_hashes));
  differs(a.rows == b.rows, "--rows", list(a.rows), list(b.rows));
  differs(a.plan_runs == b.plan_runs, "the number of runs", std::to_string(a.plan_runs),
          std::to_string(b.plan_runs));
  const auto count = [](const BatchRecord& r) { return r.shard ? r.shard->count : 1; };
  differs(count(a) == count(b), "the number of shards", std::to_string(count(a)),
          std::to_string(count(b)));
  std::string out;
  for (const auto& s : d) out += (out.empty() ? "" : "; ") + s;
  return out;
}

std::optional<RunSummary> finished_run(const BatchJob& job) {
  const fs::path summary = fs::path(job.out_dir) / "summary.json";
  std::error_code ec;
  if (!fs::exists(summary, ec)) return std::nullopt;
  try {
    RunSummary s = read_summary_json(summary.string());
    if ((s.status != "success" && s.status != "failure") || s.interrupted) return std::nullopt;
    return as_batch_row(std::move(s), job);
  } catch (const std::exception&) {
    return std::nullopt;
  }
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
  if (const std::string bad = unknown_rows(file, options); !bad.empty()) {
    std::cerr << "dock6d batch: --rows: " << bad << "\n";
    return 2;
  }
  for (const std::string& f : options.fault_files) {
    try {
      load_fault_plan(f);
    } catch (const std::exception& e) {
      std::cerr << e.what() << "\n";
      return 2;
    }
  }
  const std::vector<BatchJob> plan = plan_batch(file, options);
  const std::vector<BatchJob> jobs = options.shard ? shard_jobs(plan, *options.shard) : plan;
  if (options.seed_base) {
    if (const std::string w = development_seed_warning(file, jobs); !w.empty())
      std::cerr << "dock6d batch: warning: " << w << "\n";
  }
  const fs::path out_dir = options.out_dir;
  const std::string record_path = (out_dir / "batch.json").string();
  BatchRecord record = batch_record(options, plan.size(), jobs);
  if (options.resume) {
    BatchRecord before;
    try {
      before = read_batch_record(record_path);
    } catch (const std::exception& e) {
      std::cerr << "dock6d batch: --resume " << options.out_dir << ": " << e.what() << "\n";
      return 2;
    }
    std::string differs = same_batch(before, record);
    if (differs.empty() && before.shard != record.shard)
      differs = fmt::format("the shard differs ({} and {})",
                            before.shard ? shard_text(before.shard) : "none",
                            record.shard ? shard_text(record.shard) : "none");
    if (!differs.empty()) {
      std::cerr << "dock6d batch: --resume " << options.out_dir
                << ": the folder holds another batch: " << differs
                << " (give the options it was started with, or a new --out)\n";
      return 2;
    }
  }
  std::error_code ec;
  fs::create_directories(out_dir / "runs", ec);
  if (ec) {
    std::cerr << "dock6d batch: cannot create " << options.out_dir << ": " << ec.message() << "\n";
    return 2;
  }
  try {
    write_batch_record(record_path, record);
  } catch (const std::exception& e) {
    std::cerr << "dock6d batch: " << e.what() << "\n";
    return 2;
  }

  // What --resume keeps; the rest runs. Besides its folder, a run's row in
  // the stopped batch's results.jsonl (when the batch lived to write it)
  // has a say: a run the batch recorded as an error (it stopped it) runs
  // again.
  std::set<std::tuple<std::string, std::string, std::uint64_t>> recorded_errors;
  if (options.resume) {
    std::ifstream in(out_dir / "results.jsonl");
    for (std::string line; std::getline(in, line);) {
      try {
        const RunSummary r = summary_from_json_line(line);
        if (r.status == "error") recorded_errors.emplace(r.faults_file, r.scenario, r.seed);
      } catch (const std::exception&) {
        // A line cut short: the run folders decide.
      }
    }
  }
  std::vector<RunSummary> results(jobs.size());
  std::vector<BatchJob> todo;
  std::vector<std::size_t> todo_slot;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    std::optional<RunSummary> kept;
    if (options.resume &&
        !recorded_errors.count({jobs[i].faults_file, jobs[i].scenario, jobs[i].seed}))
      kept = finished_run(jobs[i]);
    if (kept) {
      results[i] = std::move(*kept);
    } else {
      todo.push_back(jobs[i]);
      todo_slot.push_back(i);
    }
  }
  if (options.resume)
    std::cout << fmt::format("dock6d batch: resuming {}: {} of {} runs finished, running {}\n",
                             options.out_dir, jobs.size() - todo.size(), jobs.size(), todo.size());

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
  const std::vector<RunSummary> ran = run_batch(todo, options, report);
  for (std::size_t k = 0; k < ran.size(); ++k) results[todo_slot[k]] = ran[k];
  if (options.progress) std::cout << "\n";
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  std::string command = options.command_line + " --out " + options.out_dir;
  if (options.shard) command += " --shard " + shard_text(options.shard);
  int successes = 0, interrupted = 0;
  for (const auto& r : results) {
    successes += r.status == "success";
    interrupted += r.failure_reason == "interrupted";
  }
  try {
    write_batch_results(out_dir, record, command, results, wall);
    // A stopped batch has not finished: no wall time, so merge refuses it
    // until --resume has run the rest.
    if (!interrupted) record.wall_time_s = wall;
    write_batch_record(record_path, record);
  } catch (const std::exception& e) {
    std::cerr << "dock6d batch: " << e.what() << "\n";
    return 2;
  }
  const std::string csv = (out_dir / "results.csv").string();
  const std::string md = (out_dir / "summary.md").string();
  std::cout << fmt::format(
      "dock6d batch: {}/{} runs succeeded ({:.1f} %), wall time {:.1f} s; {} and {}\n", successes,
      results.size(), results.empty() ? 0.0 : 100.0 * successes / results.size(), wall, csv, md);
  if (interrupted)
    std::cout << "dock6d batch: interrupted, " << interrupted
              << " runs not finished; the same command with --resume " << options.out_dir
              << " (in place of --out) runs them\n";
  return successes == static_cast<int>(results.size()) ? 0 : 1;
}

namespace {

// A reason merge_main refuses its input.
struct MergeError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace

BatchFolder read_batch_folder(const std::string& dir) {
  BatchFolder f;
  f.dir = dir;
  try {
    f.record = read_batch_record((fs::path(dir) / "batch.json").string());
  } catch (const std::exception& e) {
    throw MergeError(e.what());
  }
  const std::string name = f.record.shard ? "shard " + shard_text(f.record.shard) : "the batch";
  if (!f.record.wall_time_s)
    throw MergeError(
        fmt::format("{}: {} has not finished (its batch.json has no wall time); finish it with the "
                    "same `dock6d batch` command and --resume {}",
                    dir, name, dir));
  const fs::path jsonl = fs::path(dir) / "results.jsonl";
  std::ifstream in(jsonl);
  if (!in) throw MergeError(jsonl.string() + ": no such file (the batch wrote no results)");
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.empty()) continue;
    try {
      f.runs.push_back(summary_from_json_line(line));
    } catch (const std::exception& e) {
      throw MergeError(fmt::format("{}:{}: {}", jsonl.string(), n, e.what()));
    }
  }
  if (f.runs.size() != f.record.planned.size())
    throw MergeError(fmt::format("{}: {} runs, but {}/batch.json plans {}", jsonl.string(),
                                 f.runs.size(), dir, f.record.planned.size()));
  for (std::size_t i = 0; i < f.runs.size(); ++i) {
    const auto& p = f.record.planned[i];
    if (f.runs[i].scenario != p.scenario || f.runs[i].seed != p.seed)
      throw MergeError(fmt::format("{}: run {} is {} seed {}, but batch.json plans {} seed {}",
                                   jsonl.string(), i + 1, f.runs[i].scenario, f.runs[i].seed,
                                   p.scenario, p.seed));
  }
  return f;
}

namespace {

// Runs of one scenario row made differently in two shards: the first
// difference, in words; "" when every shard made its runs alike.
std::string provenance_conflict(const std::vector<BatchFolder>& shards) {
  using Get = std::function<std::string(const RunSummary&)>;
  const std::vector<std::pair<const char*, Get>> fields = {
      {"tree_hash", [](const RunSummary& r) { return r.tree_hash; }},
      {"world_file", [](const RunSummary& r) { return r.world_file; }},
      {"noise",
       [](const RunSummary& r) {
         std::string t = r.noise;
         for (const auto& [k, v] : r.noise_terms) t += fmt::format(" {}={}", k, v);
         return t;
       }},
      {"faults_file", [](const RunSummary& r) { return r.faults_file; }},
      {"calibration_file", [](const RunSummary& r) { return r.calibration_file; }},
      {"build", [](const RunSummary& r) {
         return r.dock6d_version + " " + r.git_commit + " " + r.build_type;
       }}};
  for (const auto& [field, get] : fields) {
    std::map<std::string, std::pair<std::string, std::string>> seen;  // scenario -> value, dir
    for (const BatchFolder& f : shards) {
      for (const RunSummary& r : f.runs) {
        if (r.status == "error" && r.tree_hash.empty()) continue;  // never got that far
        const std::string v = get(r);
        auto [it, fresh] = seen.try_emplace(r.faults_file + "\n" + r.scenario, v, f.dir);
        if (!fresh && it->second.first != v)
          return fmt::format("'{}' was run with {} '{}' in {} and '{}' in {}", r.scenario, field,
                             it->second.first, it->second.second, v, f.dir);
      }
    }
  }
  return "";
}

}  // namespace

int merge_main(const std::vector<std::string>& dirs, const std::string& out_dir) {
  try {
    if (dirs.empty()) throw MergeError("no shard folders given");
    std::error_code ec;
    const fs::path out_canon = fs::weakly_canonical(out_dir, ec);
    std::vector<BatchFolder> shards;
    for (const std::string& d : dirs) {
      if (fs::weakly_canonical(d, ec) == out_canon)
        throw MergeError(d + " is also --out: merge into a folder of its own");
      shards.push_back(read_batch_folder(d));
    }
    const BatchRecord& first = shards.front().record;
    for (std::size_t i = 1; i < shards.size(); ++i) {
      if (const std::string d = same_batch(first, shards[i].record); !d.empty())
        throw MergeError(fmt::format("{} and {} hold shards of different batches: {}",
                                     shards.front().dir, shards[i].dir, d));
    }
    // Every shard once.
    const int count = first.shard ? first.shard->count : 1;
    std::map<int, std::string> by_index;
    for (const BatchFolder& f : shards) {
      const int k = f.record.shard ? f.record.shard->index : 1;
      auto [it, fresh] = by_index.try_emplace(k, f.dir);
      if (!fresh)
        throw MergeError(
            fmt::format("{} and {} both hold shard {}/{}", it->second, f.dir, k, count));
    }
    std::string missing;
    for (int k = 1; k <= count; ++k)
      if (!by_index.count(k))
        missing += fmt::format("{}{}/{}", missing.empty() ? "" : ", ", k, count);
    if (!missing.empty())
      throw MergeError(fmt::format("shard{} {} {} missing (a batch of {} shards needs all of them)",
                                   missing.find(',') == std::string::npos ? "" : "s", missing,
                                   missing.find(',') == std::string::npos ? "is" : "are", count));
    if (const std::string c = provenance_conflict(shards); !c.empty())
      throw MergeError("the shards' runs were made differently: " + c);

    // The runs in the whole batch's order.
    std::vector<std::optional<RunSummary>> slots(first.plan_runs);
    std::vector<BatchRecord::Run> planned(first.plan_runs);
    std::vector<fs::path> run_dirs(first.plan_runs);
    double wall_s = 0;
    for (const BatchFolder& f : shards) {
      wall_s = std::max(wall_s, *f.record.wall_time_s);
      for (std::size_t i = 0; i < f.runs.size(); ++i) {
        const BatchRecord::Run& p = f.record.planned[i];
        if (p.index >= slots.size() || slots[p.index])
          throw MergeError(fmt::format("{}/batch.json: run {} of {} seed {} is out of place", f.dir,
                                       p.index, p.scenario, p.seed));
        slots[p.index] = f.runs[i];
        planned[p.index] = p;
        run_dirs[p.index] = fs::absolute(fs::path(f.dir) / p.dir);
      }
    }
    std::vector<RunSummary> runs;
    for (std::size_t i = 0; i < slots.size(); ++i) {
      if (!slots[i]) throw MergeError(fmt::format("run {} of the batch is in no shard", i));
      runs.push_back(*slots[i]);
    }

    const fs::path out = out_dir;
    for (const auto& p : planned) {
      const fs::path link = out / p.dir;
      if (fs::exists(fs::symlink_status(link)) && !fs::is_symlink(fs::symlink_status(link)))
        throw MergeError(
            fmt::format("{} already holds a run folder ({}): merge into a new or empty folder",
                        out_dir, link.string()));
    }
    fs::create_directories(out / "runs", ec);
    if (ec) throw MergeError("cannot create " + out_dir + ": " + ec.message());
    for (std::size_t i = 0; i < planned.size(); ++i) {
      const fs::path link = out / planned[i].dir;
      fs::create_directories(link.parent_path(), ec);
      fs::remove(link, ec);
      fs::create_directory_symlink(run_dirs[i], link, ec);
      if (ec) throw MergeError("cannot link " + link.string() + ": " + ec.message());
    }
    BatchRecord merged = first;
    merged.shard.reset();
    merged.planned = planned;
    merged.wall_time_s = wall_s;
    write_batch_results(out, merged, merged.command + " --out " + out_dir, runs, wall_s);
    write_batch_record((out / "batch.json").string(), merged);
    int successes = 0;
    for (const auto& r : runs) successes += r.status == "success";
    std::cout << fmt::format(
        "dock6d merge: {} shards, {}/{} runs succeeded ({:.1f} %); {} and {}\n", shards.size(),
        successes, runs.size(), runs.empty() ? 0.0 : 100.0 * successes / runs.size(),
        (out / "results.csv").string(), (out / "summary.md").string());
    return successes == static_cast<int>(runs.size()) ? 0 : 1;
  } catch (const MergeError& e) {
    std::cerr << "dock6d merge: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "dock6d merge: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace dock6d::tools
