// `dock6d batch MISSION.yaml --scenarios S.yaml [--runs N] [--jobs J] [--out DIR]`:
// every scenario `runs` times (seeds seed, seed+1, ...), each run a child
// `dock6d run`, J at a time; writes DIR/results.csv and DIR/summary.md
// (Table I). Extensions: --world W, --noise PROFILE, --faults F,
// --calibration C and --build-seed N are passed to every run; --seed-base N draws held-out seeds;
// --shard K/N runs one slice of the runs (`dock6d merge` joins the slices);
// --resume DIR finishes a stopped batch in DIR (app/batch.hpp).
#include "app/batch.hpp"

#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <memory>
#include <thread>

#include "tools/cli/command.hpp"

namespace {

struct BatchArgs {
  std::string mission;
  std::string scenarios;
  int runs = 0;
  int jobs = 0;
  std::string out = "out/batch";
  std::string world;
  std::string noise;
  std::string faults;
  std::vector<std::string> rows;
  std::string calibration;
  std::string build_seed;
  std::vector<std::string> raw;
  std::uint64_t seed_base = 0;
  std::string shard;
  std::string resume;
};

// " --rows 'C-1 near,C-4'" for the recorded command; "" for every row.
std::string rows_text(const std::vector<std::string>& rows) {
  if (rows.empty()) return "";
  std::string t;
  for (const auto& r : rows) t += (t.empty() ? "" : ",") + r;
  return " --rows '" + t + "'";
}

std::string self_executable() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("dock6d") : p.string();
}

const dock6d::cli::Command batch_cmd{
    "batch",
    "Run every scenario of a file many times, in parallel; write results.csv and summary.md",
    [](CLI::App& sub) {
      auto a = std::make_shared<BatchArgs>();
      sub.add_option("mission", a->mission, "Mission file")->required();
      sub.add_option("--scenarios", a->scenarios, "Scenario file (every scenario in it is run)")
          ->required();
      sub.add_option("--runs", a->runs, "Runs per scenario (default: each scenario's runs)")
          ->check(CLI::Range(1, 1000000));
      sub.add_option("--jobs,-j", a->jobs, "Runs at a time (default: the number of cores)")
          ->check(CLI::Range(1, 256));
      auto* out = sub.add_option("--out", a->out, "Output directory (default out/batch)");
      sub.add_option("--world", a->world, "World file passed to every run");
      sub.add_option("--noise", a->noise,
                     "Noise profile overriding every scenario's (e.g. hardware_like)");
      sub.add_option("--faults", a->faults,
                     "Fault file passed to every run, or a folder of them: the fault matrix "
                     "(every run once with each file; summary.md gains the fault x outcome table)");
      sub.add_option("--rows", a->rows,
                     "Only these scenario rows (names, comma-separated; default: every row)")
          ->delimiter(',');
      sub.add_option("--calibration", a->calibration,
                     "calibration.yaml passed to every run (the skills use it)");
      sub.add_option("--build-seed", a->build_seed,
                     "Build seed passed to every run (one robot for the whole batch)")
          ->check(dock6d::cli::seed_validator());
      auto* seed_base =
          sub.add_option("--seed-base", a->seed_base,
                         "Held-out seeds: row i runs N + i*S, ..., N + i*S + runs - 1 (S: the "
                         "largest runs of a row), disjoint per row, instead of its own seeds")
              ->check(dock6d::cli::seed_validator());
      sub.add_option("--shard", a->shard,
                     "Run only slice K of N (runs K, K+N, K+2N, ... of the batch); "
                     "`dock6d merge` joins the N folders")
          ->check(CLI::Validator(
              [](std::string& s) {
                std::string why;
                return dock6d::tools::parse_shard(s, &why) ? std::string() : why;
              },
              "K/N"));
      sub.add_option("--resume", a->resume,
                     "Finish the batch stopped in DIR (given in place of --out, with the options "
                     "it was started with): runs that finished are kept, the rest run")
          ->excludes(out);
      return [a, seed_base] {
        dock6d::tools::BatchOptions o;
        o.executable = self_executable();
        o.mission = a->mission;
        o.scenarios_file = a->scenarios;
        o.out_dir = a->resume.empty() ? a->out : a->resume;
        o.resume = !a->resume.empty();
        if (!a->shard.empty()) o.shard = dock6d::tools::parse_shard(a->shard);
        o.runs = a->runs;
        if (seed_base->count() > 0) o.seed_base = a->seed_base;
        o.jobs = a->jobs > 0 ? a->jobs : std::max(1u, std::thread::hardware_concurrency());
        if (!a->world.empty())
          o.extra_run_args.insert(o.extra_run_args.end(), {"--world", a->world});
        if (!a->noise.empty())
          o.extra_run_args.insert(o.extra_run_args.end(), {"--noise", a->noise});
        if (!a->faults.empty() && std::filesystem::is_directory(a->faults)) {
          try {
            o.fault_files = dock6d::tools::fault_matrix_files(a->faults);
          } catch (const std::exception& e) {
            std::cerr << "dock6d batch: --faults " << e.what() << "\n";
            return 2;
          }
        } else if (!a->faults.empty()) {
          o.extra_run_args.insert(o.extra_run_args.end(), {"--faults", a->faults});
        }
        o.rows = a->rows;
        if (!a->calibration.empty())
          o.extra_run_args.insert(o.extra_run_args.end(), {"--calibration", a->calibration});
        if (!a->build_seed.empty())
          o.extra_run_args.insert(o.extra_run_args.end(), {"--build-seed", a->build_seed});
        o.progress = isatty(STDOUT_FILENO) != 0;
        o.command_line = "dock6d batch " + a->mission + " --scenarios " + a->scenarios +
                         (a->runs ? " --runs " + std::to_string(a->runs) : "") + " --jobs " +
                         std::to_string(o.jobs) + (a->world.empty() ? "" : " --world " + a->world) +
                         (a->noise.empty() ? "" : " --noise " + a->noise) +
                         (a->faults.empty() ? "" : " --faults " + a->faults) + rows_text(a->rows) +
                         (a->calibration.empty() ? "" : " --calibration " + a->calibration) +
                         (o.seed_base ? " --seed-base " + std::to_string(a->seed_base) : "") +
                         (a->build_seed.empty() ? "" : " --build-seed " + a->build_seed);
        return dock6d::tools::batch_main(o);
      };
    }};

}  // namespace
