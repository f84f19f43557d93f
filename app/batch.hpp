// `dock6d batch`: runs every scenario of a file `runs` times, seeds seed,
// seed+1, ... (or held-out seeds from --seed-base), each run a child process `dock6d run ... --out
// DIR/runs/<scenario>_<seed>`, J at a time. A child that crashes, is killed
// or writes no summary is a run with status `error`; the batch goes on.
// Results are sorted by (scenario order in the file, seed), so results.csv
// is the same whatever J (apart from the wall-time column).
//
// Scaling out: `--shard K/N` runs every N-th run of that list from the K-th
// on, and `dock6d merge` joins the N shard folders into the results of the
// whole batch. `--resume DIR` finishes a batch that was stopped, keeping the
// runs that finished. Both rest on DIR/batch.json, the record of what the
// batch is (BatchRecord), and DIR/results.jsonl, one summary a run.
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
  std::size_t index = 0;           // in the plan of the whole (unsharded) batch
  std::size_t scenario_index = 0;  // in the scenario file
  std::string scenario;
  std::string category;
  std::string setting;
  std::uint64_t seed = 0;
  std::string out_dir;      // DIR/runs/<scenario>_<seed> (a matrix: DIR/runs/<fault>/...)
  std::string faults_file;  // a fault matrix's file for this run; empty: none (or extra_run_args)
};

// The K-th of N slices of a batch (1 <= K <= N).
struct BatchShard {
  int index = 1;  // K
  int count = 1;  // N
  bool operator==(const BatchShard&) const = default;
};

// "K/N" with 1 <= K <= N (decimal, no sign): the shard; else nullopt and,
// when `error` is given, why ("'3/2': K must be from 1 to N").
std::optional<BatchShard> parse_shard(const std::string& text, std::string* error = nullptr);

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
  // For summary.md: the command without --out, --shard and --resume (which
  // batch_main appends), so the shards of a batch and the batch itself
  // record one command.
  std::string command_line;
  std::optional<BatchShard> shard;  // run only this slice of the plan
  bool resume = false;              // out_dir holds this batch, stopped: finish it
  // The fault matrix (`--faults DIR`): every run of the plan once with each
  // of these fault files (in this order), its run folder
  // DIR/runs/<file stem>/<scenario>_<seed>; summary.md gains the fault kind
  // x outcome table (fault_matrix_markdown). Empty: no matrix.
  std::vector<std::string> fault_files;
  // Only these scenario rows of the file (by name, in file order); empty: all.
  std::vector<std::string> rows;
};

// The fault files of a matrix folder: its *.yaml files, sorted by name.
// Throws std::runtime_error when the folder holds none.
std::vector<std::string> fault_matrix_files(const std::string& dir);

// "" when every name of options.rows is a row of the file, else the message
// ("no row 'C-5' in S.yaml (expected C-1 near, ..., C-4; did you mean 'C-4'?)").
std::string unknown_rows(const ScenarioFile& file, const BatchOptions& options);

// The fault matrix table of summary.md: one row a fault file (its kinds,
// runs, docked, safe stops by reason, unsafe, errors, the longest run, what
// its `expect:` says and how many runs met it), then the totals against
// issue 15's targets. Each run counts once: error, else unsafe, else docked
// (success), else a stop with its failure reason. `fault_files` are read
// for their kinds and expectations (an unreadable one shows "?").
std::string fault_matrix_markdown(const std::vector<std::string>& fault_files,
                                  const std::vector<RunSummary>& runs);

// A directory-safe form of a scenario name: "C-1 near" -> "C-1_near".
std::string run_dir_name(const std::string& scenario, std::uint64_t seed);

// The jobs of a batch, in result order (BatchJob::index is the position).
// options.shard is not applied here: see shard_jobs.
std::vector<BatchJob> plan_batch(const ScenarioFile& file, const BatchOptions& options);

// Shard K/N of a plan: the jobs at positions K-1, K-1+N, K-1+2N, ... Taking
// every N-th job rather than a block spreads each scenario row (C-4's runs
// are the long ones) over all shards. The N shards are disjoint and their
// union is the plan.
std::vector<BatchJob> shard_jobs(const std::vector<BatchJob>& plan, BatchShard shard);

// What makes a batch folder's runs those of one batch, written to
// DIR/batch.json when the batch starts and again (with wall_time_s) when it
// ends. `dock6d merge` joins folders whose records agree (same_batch) and
// `--resume` continues only the batch its folder records.
struct BatchRecord {
  std::string mission;         // the path as given
  std::string mission_hash;    // FNV-1a 64 of the file's bytes, 16 hex digits
  std::string scenarios_file;  // the path as given
  std::string scenarios_hash;  // FNV-1a 64 of its bytes
  int runs = 0;                // --runs (0: each row's own)
  std::optional<std::uint64_t> seed_base;
  std::vector<std::string> run_args;  // passed to every run: --world, --noise, ...
  std::string dock6d;                 // version_line() of the binary that ran the batch
  std::size_t plan_runs = 0;          // runs of the whole (unsharded) batch
  std::optional<BatchShard> shard;    // none: the whole batch
  int jobs = 1;
  std::string command;                    // BatchOptions::command_line
  std::string title;                      // summary.md's title
  std::vector<std::string> fault_files;   // the matrix's (BatchOptions::fault_files)
  std::vector<std::string> fault_hashes;  // FNV-1a 64 of each
  std::vector<std::string> rows;          // BatchOptions::rows
  // This folder's runs: their position in the whole batch's plan and the
  // folder (relative to DIR) each one's `dock6d run` wrote.
  struct Run {
    std::size_t index = 0;
    std::string scenario;
    std::uint64_t seed = 0;
    std::string dir;  // runs/<scenario>_<seed>
  };
  std::vector<Run> planned;
  std::optional<double> wall_time_s;  // set when the batch has finished
};

// A finished batch folder (or one shard's): its record and its runs
// (results.jsonl), in the record's order, checked against each other: the
// runs are the ones batch.json plans, and the batch has finished. Run i's
// folder is dir / record.planned[i].dir. Throws std::runtime_error naming
// the file and what is wrong.
struct BatchFolder {
  std::string dir;
  BatchRecord record;
  std::vector<RunSummary> runs;
};
BatchFolder read_batch_folder(const std::string& dir);

// The record of a batch about to run `jobs` (the shard's or all of them) of
// a plan of `plan_runs`. Reads the mission and scenario files to hash them.
BatchRecord batch_record(const BatchOptions& options, std::size_t plan_runs,
                         const std::vector<BatchJob>& jobs);
void write_batch_record(const std::string& path, const BatchRecord& record);
// Throws std::runtime_error naming the file on a missing or malformed record.
BatchRecord read_batch_record(const std::string& path);
// "" when a and b record the same batch (shards apart), else what differs,
// in words: "the scenario file differs (hash 0123... and 4567...)".
std::string same_batch(const BatchRecord& a, const BatchRecord& b);

// A run of `--resume` that need not run again: the summary its folder holds
// when that run ended on its own (status success or failure, not
// interrupted), in the form the batch records it; else nullopt (not run,
// interrupted, crashed, an error: run it again).
std::optional<RunSummary> finished_run(const BatchJob& job);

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

// The whole command: load, plan (the shard), skip what --resume finds
// finished, run, write batch.json, results.csv, results.jsonl and
// summary.md into out_dir. Returns the exit code (0 all runs succeeded, 1
// some failed or were interrupted, 2 bad input).
int batch_main(const BatchOptions& options);

// `dock6d merge DIR... --out OUT`: joins the folders of the N shards of one
// batch (each finished) into OUT's results.csv, results.jsonl, summary.md
// and batch.json, the same as the whole batch run in one folder would have
// written (wall times aside; the wall time is the longest shard's), and
// OUT/runs/<run> links to the shards' run folders. Refuses (exit 2, the
// reason on stderr) folders that are not batches, shards of different
// batches, a shard given twice or missing, an unfinished shard, and runs of
// one scenario made differently in two shards (tree hash, world, noise,
// faults, calibration, build). Returns 0 all runs succeeded, 1 some did not.
int merge_main(const std::vector<std::string>& dirs, const std::string& out_dir);

// Progress line: "[#####-----]  45/90  ok 44  fail 1  elapsed 1m02s  ETA 1m15s".
std::string progress_line(std::size_t done, std::size_t total, int ok, int failed, double elapsed_s,
                          int width = 30);

}  // namespace dock6d::tools
