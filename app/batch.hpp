// `dock6d batch`: runs every scenario of a file `runs` times, seeds seed,
// seed+1, ... (or held-out seeds from --seed-base), each run a child process `dock6d run ... --out
// DIR/runs/<scenario>_<seed>`, J at a time. A child that crashes or writes no
// summary is a run with status `error`; the batch goes on. Results are
// sorted by (scenario order in the file, seed), so results.csv is the same
// whatever J (apart from the wall-time column).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "app/results.hpp"
#include "app/scenario.hpp"

namespace dock6d::tools {

struct BatchJob {
  std::size_t scenario_index = 0;  // in the scenario file
  std::string scenario;
  std::string category;
  std::string setting;
  std::uint64_t seed = 0;
  std::string out_dir;  // DIR/runs/<scenario>_<seed>
};

struct BatchOptions {
  std::string executable;  // the dock6d binary (children run `<exe> run ...`)
  std::string mission;
  std::string scenarios_file;
  std::string out_dir = "out/batch";
  int runs = 0;  // > 0: overrides every scenario's runs
  // Held-out seeds: row i (0-based, in file order) runs seeds
  // seed_base + i * S, ..., + runs - 1 instead of its own seed, where S is
  // the largest runs of any row in the batch, so the rows' seed sets are
  // disjoint. Empty: each row's own seed.
  std::optional<std::uint64_t> seed_base;
  int jobs = 2;
  std::vector<std::string> extra_run_args;  // passed to every `run` (--world W, --noise P, ...)
  bool progress = false;                    // draw a progress bar on stderr/stdout
  std::string command_line;                 // for summary.md
};

// A directory-safe form of a scenario name: "C-1 near" -> "C-1_near".
std::string run_dir_name(const std::string& scenario, std::uint64_t seed);

// The jobs of a batch, in result order.
std::vector<BatchJob> plan_batch(const ScenarioFile& file, const BatchOptions& options);

// The seeds used in development (docs/results.md): 1001..9100 and each row's
// own seed..seed+runs-1. Empty if `jobs` draws none of them, else a sentence
// naming the first one drawn.
std::string development_seed_warning(const ScenarioFile& file, const std::vector<BatchJob>& jobs);

// A plan with seed_base whose last seed would pass 2^64 - 1: the message, else "".
std::string seed_base_overflow(const ScenarioFile& file, const BatchOptions& options);

// The argv of one child (argv[0] is the executable).
std::vector<std::string> child_argv(const BatchOptions& options, const BatchJob& job);

// Runs the jobs, `options.jobs` at a time, and returns one summary a job in
// job order. on_done (optional) is called after each job finishes with the
// number done so far. SIGINT/SIGTERM stop starting new jobs, forward
// SIGTERM to the running children and return what finished (interrupted
// jobs count as error with reason `interrupted`).
std::vector<RunSummary> run_batch(const std::vector<BatchJob>& jobs, const BatchOptions& options,
                                  const std::function<void(std::size_t done, std::size_t total,
                                                           const RunSummary& last)>& on_done = {});

// The whole command: load, plan, run, write results.csv and summary.md into
// out_dir. Returns the exit code (0 all runs succeeded, 1 some failed, 2 bad
// input).
int batch_main(const BatchOptions& options);

// Progress line: "[#####-----]  45/90  ok 44  fail 1  elapsed 1m02s  ETA 1m15s".
std::string progress_line(std::size_t done, std::size_t total, int ok, int failed, double elapsed_s,
                          int width = 30);

}  // namespace dock6d::tools
