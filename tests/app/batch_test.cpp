// dock6d batch's runner: job plan, child processes J at a time, a crashing
// or killed child is an error row, results in the same order whatever J,
// SIGTERM stops the batch and --resume finishes it; shards are disjoint and
// cover the batch, and merging them gives the whole batch's results. A
// fault matrix runs every row once with each fault file and writes the
// fault kind x outcome table.
#include "app/batch.hpp"

#include <gtest/gtest.h>
#include <pthread.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <limits>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include "tests/support/dock6d_cli.hpp"

namespace dock6d::tools {
namespace {

namespace fs = std::filesystem;
using dock6d::testing::read_text;
using dock6d::testing::results_without_wall_time;

const char* kScenarios = R"(scenarios:
  - {name: C-1 near, category: C-1, runs: 3, seed: 1}
  - {name: C-2 left, category: C-2, runs: 2, seed: 10}
)";

// A stand-in for `dock6d run`: writes a summary from its arguments; seed 2
// crashes, seed 11 fails with dock_miss. Like `dock6d run`, it writes an
// `incomplete` summary first, and on SIGTERM an interrupted one. It takes
// FAKE_RUN_S seconds (default 0) and notes each seed it runs in the batch
// folder's ran.log; FAKE_TREE_HASH is the tree hash it reports.
const char* kFakeRun = R"(#!/bin/sh
# argv: run MISSION --scenario S#NAME --seed N --out DIR
seed="$6"; out="$8"
mkdir -p "$out"
echo "$seed" >> "$out/../../ran.log"
printf '{"seed":%s,"status":"error","failure_reason":"incomplete"}\n' "$seed" > "$out/summary.json"
trap 'printf "{\"seed\":%s,\"status\":\"failure\",\"failure_reason\":\"interrupted\",\"interrupted\":true}\n" "$seed" > "$out/summary.json"; exit 1' TERM
if [ -n "$FAKE_RUN_S" ]; then sleep "$FAKE_RUN_S" & wait $!; fi
case "$seed" in
  2) kill -SEGV $$ ;;
  11) status=failure; reason=dock_miss ;;
  *) status=success; reason= ;;
esac
printf '{"mission":"m","scenario":"x","seed":%s,"status":"%s","failure_reason":"%s","sim_time_s":%s.5,"docked":true,"lifted":true,"time_to_dock_s":4,"tree_hash":"%s","noise":"ideal","noise_terms":{"pixel_noise_sigma":0.5}}\n' "$seed" "$status" "$reason" "$seed" "$FAKE_TREE_HASH" > "$out/summary.json"
exit 0
)";

// A stand-in whose seeds end in every way a run can go wrong.
const char* kErrorsRun = R"(#!/bin/sh
seed="$6"; out="$8"
mkdir -p "$out"
printf '{"seed":%s,"status":"error","failure_reason":"incomplete"}\n' "$seed" > "$out/summary.json"
ok='{"status":"success","docked":true,"lifted":true}'
case "$seed" in
  1) echo "$ok" > "$out/summary.json" ;;
  2) kill -SEGV $$ ;;
  3) kill -KILL $$ ;;
  4) trap 'echo "{\"status\":\"failure\",\"failure_reason\":\"interrupted\",\"interrupted\":true}" > "$out/summary.json"; exit 1' TERM
     kill -TERM $$ ;;
  5) echo "$ok" > "$out/summary.json"; exit 3 ;;
  6) rm "$out/summary.json" ;;
  7) echo '{"status": ' > "$out/summary.json" ;;
  8) echo '{"status":"error","failure_reason":"invalid_world","failure_message":"w.yaml:1:1: bad"}' > "$out/summary.json"; exit 2 ;;
esac
exit 0
)";

// A stand-in run that, stopped, writes a summary that does not say so (a
// run stopped in the evaluator's hold check finds the target not held).
const char* kLateRun = R"(#!/bin/sh
seed="$6"; out="$8"
mkdir -p "$out"
echo "$seed" >> "$out/../../ran.log"
trap 'kill $! 2>/dev/null; echo "{\"status\":\"failure\",\"failure_reason\":\"not_held\"}" > "$out/summary.json"; exit 1' TERM
sleep 30 & wait $!
)";

// A stand-in run that only waits to be stopped.
const char* kSlowRun = "#!/bin/sh\nexec sleep 30\n";

class BatchRunner : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("dock6d_batch_test_" + std::to_string(getpid()));
    fs::create_directories(dir_);
    std::ofstream(dir_ / "s.yaml") << kScenarios;
    std::ofstream(dir_ / "m.yaml") << "mission: m\n";
    std::ofstream(dir_ / "fake_run") << kFakeRun;
    fs::permissions(dir_ / "fake_run", fs::perms::owner_all);
    unsetenv("FAKE_RUN_S");
    unsetenv("FAKE_TREE_HASH");
  }
  void TearDown() override {
    unsetenv("FAKE_RUN_S");
    unsetenv("FAKE_TREE_HASH");
    fs::remove_all(dir_);
  }

  BatchOptions options(int jobs, const std::string& out) {
    BatchOptions o;
    o.executable = (dir_ / "fake_run").string();
    o.mission = (dir_ / "m.yaml").string();
    o.scenarios_file = (dir_ / "s.yaml").string();
    o.out_dir = (dir_ / out).string();
    o.jobs = jobs;
    o.command_line = "dock6d batch m.yaml --scenarios s.yaml";
    return o;
  }

  BatchOptions shard(int k, int n, const std::string& out) {
    BatchOptions o = options(2, out);
    o.shard = BatchShard{k, n};
    return o;
  }

  // A file of a batch folder with the folder's path made DIR and the wall
  // times (summary.md's last line) left out: what merged and whole batches
  // must have alike.
  std::string without_wall_time(const std::string& out, const std::string& file) {
    if (file == "results.csv") return results_without_wall_time(dir_ / out);
    std::string text = read_text(dir_ / out / file);
    const std::string path = (dir_ / out).string();
    for (std::size_t at; (at = text.find(path)) != std::string::npos;)
      text.replace(at, path.size(), "DIR");
    std::stringstream in(text);
    std::string line, kept;
    const std::regex wall(R"("wall_time_s":[^,}]*)");
    while (std::getline(in, line)) {
      if (line.find(" at a time, wall time ") != std::string::npos) continue;
      kept += std::regex_replace(line, wall, "") + "\n";
    }
    return kept;
  }

  // The seeds the stand-in ran into `out`, in the order they started
  // (with one job at a time), else sorted.
  std::vector<std::string> ran(const std::string& out, bool sorted = false) {
    std::ifstream in(dir_ / out / "ran.log");
    std::vector<std::string> seeds;
    for (std::string l; std::getline(in, l);) seeds.push_back(l);
    if (sorted) std::sort(seeds.begin(), seeds.end());
    return seeds;
  }

  // A thread that sends SIGTERM to this one (the batch's) `delay_ms` after
  // `file` appears, looking for it every 10 ms, `tries` times at most.
  static std::thread sigterm_after(const fs::path& file, int tries, int delay_ms) {
    const pthread_t batch_thread = pthread_self();
    return std::thread([batch_thread, file, tries, delay_ms] {
      for (int i = 0; i < tries && !fs::exists(file); ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
      pthread_kill(batch_thread, SIGTERM);
    });
  }

  // merge_main's exit code and what it printed on stderr.
  std::pair<int, std::string> merge(const std::vector<std::string>& shards,
                                    const std::string& out) {
    std::vector<std::string> dirs;
    for (const auto& s : shards) dirs.push_back((dir_ / s).string());
    ::testing::internal::CaptureStderr();
    const int code = merge_main(dirs, (dir_ / out).string());
    return {code, ::testing::internal::GetCapturedStderr()};
  }

  fs::path dir_;
};

TEST_F(BatchRunner, PlansSeedsPerScenarioAndRunOverride) {
  const ScenarioFile f = parse_scenario_text(kScenarios, "s.yaml");
  auto o = options(2, "out");
  auto jobs = plan_batch(f, o);
  ASSERT_EQ(jobs.size(), 5u);
  EXPECT_EQ(jobs[0].seed, 1u);
  EXPECT_EQ(jobs[2].seed, 3u);
  EXPECT_EQ(jobs[3].seed, 10u);
  EXPECT_EQ(fs::path(jobs[0].out_dir).filename(), "C-1_near_1");
  const auto argv = child_argv(o, jobs[3]);
  EXPECT_EQ(argv[1], "run");
  EXPECT_EQ(argv[4], o.scenarios_file + "#C-2 left");
  EXPECT_EQ(argv[6], "10");
  o.runs = 4;
  EXPECT_EQ(plan_batch(f, o).size(), 8u);
}

TEST_F(BatchRunner, AFaultMatrixRunsTheRowsOnceWithEachFileAndTablesTheOutcomes) {
  fs::create_directories(dir_ / "faults");
  std::ofstream(dir_ / "faults" / "a_stuck.yaml")
      << "faults: [{type: wheel_stuck, start_s: 1, duration_s: 2}]\nexpect: docked\n";
  std::ofstream(dir_ / "faults" / "b_latch.yaml")
      << "faults: [{type: latch_failure}, {type: target_nudge, impulse_n_s: [0, 0.1, 0]}]\n"
         "expect: {outcome: stopped, reason: dock_miss, within_s: 20}\n";
  std::ofstream(dir_ / "faults" / "notes.txt") << "not a fault file\n";
  auto o = options(1, "matrix");
  o.fault_files = fault_matrix_files((dir_ / "faults").string());
  ASSERT_EQ(o.fault_files.size(), 2u);
  EXPECT_EQ(fs::path(o.fault_files[0]).filename(), "a_stuck.yaml");
  o.rows = {"C-2 left"};
  const auto jobs = plan_batch(parse_scenario_text(kScenarios, "s.yaml"), o);
  ASSERT_EQ(jobs.size(), 4u);  // 2 files x C-2 left's 2 seeds
  EXPECT_EQ(jobs[0].scenario, "C-2 left");
  EXPECT_EQ(fs::path(jobs[1].out_dir).lexically_relative(dir_ / "matrix"),
            fs::path("runs/a_stuck/C-2_left_11"));
  EXPECT_EQ(jobs[2].faults_file, o.fault_files[1]);
  const auto argv = child_argv(o, jobs[2]);
  ASSERT_GE(argv.size(), 2u);
  EXPECT_EQ(argv[argv.size() - 2], "--faults");
  EXPECT_EQ(argv.back(), o.fault_files[1]);

  EXPECT_EQ(batch_main(o), 1);  // seed 11 fails dock_miss in both
  const std::string md = read_text(dir_ / "matrix" / "summary.md");
  EXPECT_NE(md.find("## Fault matrix"), std::string::npos) << md;
  EXPECT_NE(
      md.find("| a_stuck | wheel_stuck | 2 | 1 | dock_miss: 1 | 0 | 0 | 11.5 | docked | 1/2 |"),
      std::string::npos)
      << md;
  EXPECT_NE(md.find("| b_latch | latch_failure, target_nudge | 2 | 1 | dock_miss: 1 | 0 | 0 | 11.5 "
                    "| stopped: dock_miss by 20 s | 1/2 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("Recoverable faults (expect: docked): 1/2 docked (50.0 %"), std::string::npos);
  const std::string csv = results_without_wall_time(dir_ / "matrix");
  EXPECT_NE(csv.find(o.fault_files[1]), std::string::npos);
  // --resume of the finished matrix keeps every run and writes the same table.
  const auto before = ran("matrix/runs");
  o.resume = true;
  EXPECT_EQ(batch_main(o), 1);
  EXPECT_EQ(ran("matrix/runs"), before);
  EXPECT_EQ(results_without_wall_time(dir_ / "matrix"), csv);
  // A row that is not in the file: exit 2 with a did-you-mean.
  o.resume = false;
  o.rows = {"C-2 lef"};
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(batch_main(o), 2);
  EXPECT_NE(::testing::internal::GetCapturedStderr().find("did you mean 'C-2 left'?"),
            std::string::npos);
}

TEST(FaultMatrixTable, UnsafeAndErrorRunsCountAsSuchWhateverTheirStatus) {
  const fs::path f =
      fs::temp_directory_path() / ("dock6d_matrix_" + std::to_string(getpid()) + ".yaml");
  std::ofstream(f) << "faults: [{type: module_dead, module: 1}]\n"
                      "expect: {outcome: stopped, reason: module_dead, within_s: 60}\n";
  std::vector<RunSummary> runs(4);
  for (auto& r : runs) r.faults_file = f.string();
  runs[0].status = "failure", runs[0].failure_reason = "module_dead", runs[0].sim_time_s = 40;
  runs[1].status = "failure", runs[1].failure_reason = "module_dead", runs[1].sim_time_s = 75;
  runs[2].status = "success", runs[2].unsafe = true, runs[2].sim_time_s = 50;
  runs[3].status = "error", runs[3].failure_reason = "crashed";
  const std::string md = fault_matrix_markdown({f.string()}, runs);
  // Run 1 stopped too late for its expectation; run 2 docked unsafe.
  EXPECT_NE(md.find("| module_dead | 4 | 0 | module_dead: 2 | 1 | 1 | 75.0 | stopped: module_dead "
                    "by 60 s | 1/4 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("Unsafe runs: 1; errors (crash, hang, kill): 1."), std::string::npos) << md;
  fs::remove(f);
}

TEST_F(BatchRunner, SeedBaseDrawsDisjointSeedSetsPerRow) {
  const ScenarioFile f = parse_scenario_text(kScenarios, "s.yaml");
  auto o = options(2, "out");
  o.seed_base = 100001;
  auto jobs = plan_batch(f, o);
  ASSERT_EQ(jobs.size(), 5u);  // C-1 near 3 runs, C-2 left 2: the stride is 3
  std::vector<std::uint64_t> seeds;
  for (const auto& j : jobs) seeds.push_back(j.seed);
  EXPECT_EQ(seeds, (std::vector<std::uint64_t>{100001, 100002, 100003, 100004, 100005}));
  EXPECT_EQ(fs::path(jobs[3].out_dir).filename(), "C-2_left_100004");
  EXPECT_EQ(child_argv(o, jobs[3])[6], "100004");
  EXPECT_EQ(development_seed_warning(f, jobs), "");
  o.runs = 10;  // every row 10 runs: row i starts at base + 10 i
  jobs = plan_batch(f, o);
  ASSERT_EQ(jobs.size(), 20u);
  EXPECT_EQ(jobs[9].seed, 100010u);
  EXPECT_EQ(jobs[10].seed, 100011u);
  EXPECT_EQ(jobs[10].scenario, "C-2 left");
  // A base inside the development seeds is not held out.
  o.seed_base = 9000;
  EXPECT_NE(development_seed_warning(f, plan_batch(f, o))
                .find("C-1 near seed 9000 is a development "
                      "seed"),
            std::string::npos);
  o.seed_base = std::numeric_limits<std::uint64_t>::max() - 5;
  EXPECT_NE(seed_base_overflow(f, o), "");
  EXPECT_EQ(batch_main(o), 2);
  o.seed_base.reset();
  EXPECT_EQ(plan_batch(f, o)[0].seed, 1u);  // without it, each row's own seeds
}

TEST_F(BatchRunner, CrashingChildIsAnErrorAndResultsDoNotDependOnJobs) {
  ASSERT_EQ(batch_main(options(1, "j1")), 1);  // not every run succeeded
  ASSERT_EQ(batch_main(options(3, "j3")), 1);
  const std::string one = results_without_wall_time(dir_ / "j1");
  EXPECT_EQ(one, results_without_wall_time(dir_ / "j3"));
  std::ifstream in(dir_ / "j1" / "results.csv");
  std::string header, row;
  std::getline(in, header);
  std::vector<std::string> rows;
  while (std::getline(in, row)) rows.push_back(row);
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[0].rfind("C-1 near,C-1,1,success,,1.500,", 0), 0u) << rows[0];
  EXPECT_EQ(rows[1].rfind("C-1 near,C-1,2,error,crashed,", 0), 0u) << rows[1];
  EXPECT_EQ(rows[4].rfind("C-2 left,C-2,11,failure,dock_miss,", 0), 0u) << rows[4];
  std::ifstream md(dir_ / "j1" / "summary.md");
  std::stringstream text;
  text << md.rdbuf();
  EXPECT_NE(text.str().find("| C-1 | near | 3 | 2 | 66.7 | 4.0 | error: crashed 1 |"),
            std::string::npos)
      << text.str();
  EXPECT_TRUE(fs::exists(dir_ / "j1" / "runs" / "C-1_near_2" / "run.log"));
}

TEST_F(BatchRunner, BadScenarioFileIsExitTwo) {
  std::ofstream(dir_ / "bad.yaml") << "scenarios:\n  - {name: a}\n";
  auto o = options(1, "bad");
  o.scenarios_file = (dir_ / "bad.yaml").string();
  EXPECT_EQ(batch_main(o), 2);
  o.scenarios_file = (dir_ / "s.yaml").string();
  o.mission = (dir_ / "missing.yaml").string();
  EXPECT_EQ(batch_main(o), 2);
}

TEST_F(BatchRunner, SigtermStopsTheJobsAndRestoresTheHandler) {
  std::ofstream(dir_ / "slow_run") << kSlowRun;
  fs::permissions(dir_ / "slow_run", fs::perms::owner_all);
  auto o = options(2, "stopped");
  o.executable = (dir_ / "slow_run").string();
  const auto jobs = plan_batch(parse_scenario_text(kScenarios, "s.yaml"), o);
  ASSERT_EQ(jobs.size(), 5u);
  // SIGTERM to this thread once the first two children are running (their
  // logs exist), so the batch's handler is in place.
  std::thread stopper = sigterm_after(fs::path(jobs[1].out_dir) / "run.log", 500, 100);
  const auto start = std::chrono::steady_clock::now();
  const std::vector<RunSummary> results = run_batch(jobs, o);
  const double took_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  stopper.join();
  EXPECT_LT(took_s, 10.0);  // the children (sleep 30) were stopped, not waited for
  ASSERT_EQ(results.size(), 5u);
  for (const auto& r : results) {
    EXPECT_EQ(r.status, "error");
    EXPECT_EQ(r.failure_reason, "interrupted");
  }
  EXPECT_EQ(results[0].failure_message, "the batch was interrupted");
  EXPECT_EQ(results[1].failure_message, "the batch was interrupted");
  EXPECT_EQ(results[4].failure_message, "not run: the batch was interrupted");
  EXPECT_FALSE(fs::exists(fs::path(jobs[4].out_dir)));
  struct sigaction now {};
  sigaction(SIGTERM, nullptr, &now);
  EXPECT_EQ(now.sa_handler, SIG_DFL);  // what the test process had before
}

TEST(BatchShards, ParseAcceptsKOfNAndRefusesTheRest) {
  ASSERT_TRUE(parse_shard("1/1"));
  EXPECT_EQ(*parse_shard("3/10"), (BatchShard{3, 10}));
  EXPECT_EQ(*parse_shard("10/10"), (BatchShard{10, 10}));
  for (const char* bad : {"0/2", "3/2", "1/0", "0/0", "-1/2", "+1/2", "1/-2", "a/b", "2", "", "/",
                          "1/", "/3", "1/2/3", "1.5/3", " 1/2", "1/2 ", "1234567890/1234567891"}) {
    std::string why;
    EXPECT_FALSE(parse_shard(bad, &why)) << bad;
    EXPECT_EQ(why.rfind(std::string("'") + bad + "': ", 0), 0u) << why;
  }
  std::string why;
  parse_shard("3/2", &why);
  EXPECT_EQ(why, "'3/2': K must be from 1 to N");
}

// A batch is of one mission: when the mission or the world file it runs
// changes under it (an edit, a merge into the working tree), no new run
// starts, and the runs not started say why (--resume runs them once the file
// is back).
TEST_F(BatchRunner, AnInputChangedUnderTheBatchStartsNoNewRun) {
  std::ofstream(dir_ / "w.yaml") << "world: w\n";
  for (const std::string file : {"m.yaml", "w.yaml"}) {
    const std::string out = "changed_" + file;
    BatchOptions o = options(1, out);
    o.extra_run_args = {"--world", (dir_ / "w.yaml").string()};
    const auto jobs = plan_batch(parse_scenario_text(kScenarios, "s.yaml"), o);
    ASSERT_EQ(jobs.size(), 5u);
    const std::string before = read_text(dir_ / file);
    const auto edit = [&](std::size_t done, std::size_t, const RunSummary&) {
      if (done == 1) std::ofstream(dir_ / file, std::ios::app) << "# edited\n";
    };
    ::testing::internal::CaptureStderr();
    const std::vector<RunSummary> results = run_batch(jobs, o, edit);
    const std::string said = ::testing::internal::GetCapturedStderr();
    std::ofstream(dir_ / file) << before;
    EXPECT_EQ(ran(out), (std::vector<std::string>{"1"})) << file;
    ASSERT_EQ(results.size(), 5u);
    EXPECT_EQ(results[0].status, "success");
    const std::string what = file == "m.yaml" ? "the mission file " : "the world file ";
    for (std::size_t i = 1; i < results.size(); ++i) {
      EXPECT_EQ(results[i].failure_reason, "interrupted") << file << " " << i;
      EXPECT_NE(results[i].failure_message.find("not run: " + what + (dir_ / file).string() +
                                                " changed under the batch"),
                std::string::npos)
          << results[i].failure_message;
    }
    EXPECT_NE(said.find("no new run starts"), std::string::npos) << said;
  }
}

TEST_F(BatchRunner, ShardsAreDisjointAndCoverTheBatchRunForRun) {
  const ScenarioFile f = parse_scenario_text(kScenarios, "s.yaml");
  auto o = options(2, "out");
  o.runs = 7;  // 14 runs: 7 of C-1 near, then 7 of C-2 left
  const std::vector<BatchJob> plan = plan_batch(f, o);
  ASSERT_EQ(plan.size(), 14u);
  for (std::size_t i = 0; i < plan.size(); ++i) EXPECT_EQ(plan[i].index, i);
  for (int n = 1; n <= 16; ++n) {
    std::vector<int> seen(plan.size(), 0);
    std::size_t smallest = plan.size(), largest = 0;
    for (int k = 1; k <= n; ++k) {
      const std::vector<BatchJob> s = shard_jobs(plan, {k, n});
      smallest = std::min(smallest, s.size());
      largest = std::max(largest, s.size());
      for (std::size_t i = 0; i < s.size(); ++i) {
        ++seen[s[i].index];
        // The job itself, not a copy with another seed or folder.
        EXPECT_EQ(s[i].seed, plan[s[i].index].seed);
        EXPECT_EQ(s[i].out_dir, plan[s[i].index].out_dir);
        if (i > 0) {
          EXPECT_LT(s[i - 1].index, s[i].index);  // in the batch's order
        }
      }
    }
    for (std::size_t i = 0; i < plan.size(); ++i)
      EXPECT_EQ(seen[i], 1) << "run " << i << " with " << n << " shards";
    EXPECT_LE(largest - smallest, 1u) << n << " shards";
  }
  // Every third run from the second: both rows in each shard.
  std::vector<std::uint64_t> seeds;
  for (const auto& j : shard_jobs(plan, {2, 3})) seeds.push_back(j.seed);
  EXPECT_EQ(seeds, (std::vector<std::uint64_t>{2, 5, 10, 13, 16}));
}

TEST_F(BatchRunner, MergedShardsAreTheWholeBatch) {
  ASSERT_EQ(batch_main(options(2, "whole")), 1);  // seed 2 crashes, seed 11 fails
  // The plan is seeds 1 2 3 10 11: shard 1/3 runs 1 and 10, 2/3 runs 2 and
  // 11, 3/3 runs 3.
  ASSERT_EQ(batch_main(shard(1, 3, "s1")), 0);
  ASSERT_EQ(batch_main(shard(2, 3, "s2")), 1);
  ASSERT_EQ(batch_main(shard(3, 3, "s3")), 0);
  EXPECT_EQ(ran("s1", true), (std::vector<std::string>{"1", "10"}));
  EXPECT_EQ(ran("s2", true), (std::vector<std::string>{"11", "2"}));
  EXPECT_EQ(ran("s3", true), (std::vector<std::string>{"3"}));
  const auto [code, err] = merge({"s3", "s1", "s2"}, "merged");  // in any order
  EXPECT_EQ(code, 1) << err;                                     // not every run succeeded
  EXPECT_EQ(err, "");
  for (const char* file : {"results.csv", "results.jsonl", "summary.md"})
    EXPECT_EQ(without_wall_time("merged", file), without_wall_time("whole", file)) << file;
  EXPECT_NE(without_wall_time("merged", "summary.md")
                .find("Command: `dock6d batch m.yaml "
                      "--scenarios s.yaml --out DIR`"),
            std::string::npos);
  EXPECT_NE(without_wall_time("s2", "summary.md").find("--out DIR --shard 2/3`"),
            std::string::npos);
  // The merged folder's runs are the shards' run folders.
  const fs::path link = dir_ / "merged" / "runs" / "C-2_left_11";
  ASSERT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(fs::canonical(link), fs::canonical(dir_ / "s2" / "runs" / "C-2_left_11"));
  const BatchRecord merged = read_batch_record((dir_ / "merged" / "batch.json").string());
  EXPECT_FALSE(merged.shard);
  EXPECT_EQ(merged.planned.size(), 5u);
  EXPECT_EQ(same_batch(merged, read_batch_record((dir_ / "whole" / "batch.json").string())), "");
  // Merging again into the same folder replaces its links and results.
  EXPECT_EQ(merge({"s1", "s2", "s3"}, "merged").first, 1);
  EXPECT_EQ(without_wall_time("merged", "results.csv"), without_wall_time("whole", "results.csv"));
}

TEST_F(BatchRunner, MergeRefusesWhatIsNotOneWholeBatch) {
  ASSERT_EQ(batch_main(shard(1, 2, "a1")), 1);
  ASSERT_EQ(batch_main(shard(2, 2, "a2")), 1);
  std::filesystem::create_directories(dir_ / "empty");
  auto refused = [&](const std::vector<std::string>& dirs, const std::string& out,
                     const std::string& says) {
    const auto [code, err] = merge(dirs, out);
    EXPECT_EQ(code, 2) << err;
    EXPECT_NE(err.find(says), std::string::npos) << err;
  };
  refused({"a1"}, "m", "shard 2/2 is missing");
  refused({"a1", "a1", "a2"}, "m", "both hold shard 1/2");
  refused({"a1", "a2", "empty"}, "m", "not a dock6d batch folder");
  refused({"a1", "a2"}, "a2", "is also --out");
  refused({}, "m", "no shard folders given");
  // Another batch: other --runs, other noise, other seeds, other scenarios.
  auto other = shard(2, 2, "b2");
  other.runs = 3;
  ASSERT_EQ(batch_main(other), 1);
  refused({"a1", "b2"}, "m", "--runs differs (0 and 3)");
  other = shard(2, 2, "c2");
  other.extra_run_args = {"--noise", "hardware_like"};
  ASSERT_EQ(batch_main(other), 1);
  refused({"a1", "c2"}, "m",
          "the options passed to every run differs ('' and '--noise hardware_like')");
  other = shard(2, 2, "d2");
  other.seed_base = 100001;
  ASSERT_EQ(batch_main(other), 0);
  refused({"a1", "d2"}, "m", "--seed-base differs (none and 100001)");
  refused({"a1", "a2", "d2"}, "m", "different batches");
  std::ofstream(dir_ / "s.yaml", std::ios::app)
      << "  - {name: C-3 back, category: C-3, runs: 1, seed: 20}\n";
  ASSERT_EQ(batch_main(shard(2, 2, "e2")), 1);
  refused({"a1", "e2"}, "m", "the scenario file differs");
  std::ofstream(dir_ / "s.yaml") << kScenarios;
  ASSERT_EQ(batch_main(shard(2, 3, "f2")), 1);
  refused({"a1", "f2"}, "m", "the number of shards differs (2 and 3)");
  // The same options, but a shard whose runs were made with another tree.
  setenv("FAKE_TREE_HASH", "0123456789abcdef", 1);
  ASSERT_EQ(batch_main(shard(2, 2, "g2")), 1);
  refused({"a1", "g2"}, "m", "was run with tree_hash '' in");
  // A shard that has not finished (stopped): no wall time in its batch.json.
  BatchRecord r = read_batch_record((dir_ / "a2" / "batch.json").string());
  r.wall_time_s.reset();
  write_batch_record((dir_ / "a2" / "batch.json").string(), r);
  refused({"a1", "a2"}, "m", "shard 2/2 has not finished");
  EXPECT_FALSE(fs::exists(dir_ / "m" / "results.csv"));  // nothing was written
}

TEST_F(BatchRunner, ResumeAfterSigtermGivesTheUninterruptedResults) {
  setenv("FAKE_RUN_S", "0.3", 1);
  ASSERT_EQ(batch_main(options(1, "whole")), 1);
  auto o = options(1, "stopped");
  const auto jobs = plan_batch(parse_scenario_text(kScenarios, "s.yaml"), o);
  // SIGTERM once the third run (seed 3) has started: seed 1 has finished,
  // seed 2 has crashed, seed 3 is stopped, 10 and 11 never start.
  std::thread stopper = sigterm_after(fs::path(jobs[2].out_dir) / "summary.json", 1000, 100);
  ::testing::internal::CaptureStdout();
  EXPECT_EQ(batch_main(o), 1);
  const std::string said = ::testing::internal::GetCapturedStdout();
  stopper.join();
  EXPECT_NE(said.find("interrupted, 3 runs not finished"), std::string::npos) << said;
  EXPECT_EQ(ran("stopped"), (std::vector<std::string>{"1", "2", "3"}));
  const std::string stopped_csv = results_without_wall_time(dir_ / "stopped");
  EXPECT_NE(stopped_csv.find("C-1 near,C-1,3,error,interrupted,"), std::string::npos)
      << stopped_csv;
  EXPECT_NE(stopped_csv.find("C-2 left,C-2,11,error,interrupted,"), std::string::npos);
  EXPECT_FALSE(read_batch_record((dir_ / "stopped" / "batch.json").string()).wall_time_s);

  o.resume = true;
  ::testing::internal::CaptureStdout();
  EXPECT_EQ(batch_main(o), 1);
  const std::string resumed = ::testing::internal::GetCapturedStdout();
  EXPECT_NE(resumed.find("resuming " + o.out_dir + ": 1 of 5 runs finished, running 4"),
            std::string::npos)
      << resumed;
  // Seed 1 is not run again; the crash (an error) and the rest are.
  EXPECT_EQ(ran("stopped"), (std::vector<std::string>{"1", "2", "3", "2", "3", "10", "11"}));
  for (const char* file : {"results.csv", "results.jsonl", "summary.md"})
    EXPECT_EQ(without_wall_time("stopped", file), without_wall_time("whole", file)) << file;
  EXPECT_TRUE(read_batch_record((dir_ / "stopped" / "batch.json").string()).wall_time_s);
  // Resumed again, it runs only its error (the crash) again.
  EXPECT_EQ(batch_main(o), 1);
  EXPECT_EQ(ran("stopped").size(), 8u);
  EXPECT_EQ(ran("stopped").back(), "2");
  EXPECT_EQ(without_wall_time("stopped", "results.csv"), without_wall_time("whole", "results.csv"));
}

TEST_F(BatchRunner, ARunTheBatchStoppedIsRunAgainWhateverItsSummarySays) {
  ASSERT_EQ(batch_main(options(1, "whole")), 1);
  std::ofstream(dir_ / "late_run") << kLateRun;
  fs::permissions(dir_ / "late_run", fs::perms::owner_all);
  auto o = options(1, "late");
  o.executable = (dir_ / "late_run").string();
  std::thread stopper = sigterm_after(dir_ / "late" / "ran.log", 1000, 200);
  EXPECT_EQ(batch_main(o), 1);
  stopper.join();
  EXPECT_EQ(read_summary_json((dir_ / "late" / "runs" / "C-1_near_1" / "summary.json").string())
                .failure_reason,
            "not_held");  // the run's own word: a finished failure
  EXPECT_NE(results_without_wall_time(dir_ / "late").find("C-1 near,C-1,1,error,interrupted,"),
            std::string::npos);
  o.executable = (dir_ / "fake_run").string();
  o.resume = true;
  EXPECT_EQ(batch_main(o), 1);
  EXPECT_EQ(ran("late"), (std::vector<std::string>{"1", "1", "2", "3", "10", "11"}));
  EXPECT_EQ(without_wall_time("late", "results.csv"), without_wall_time("whole", "results.csv"));
}

TEST_F(BatchRunner, ResumeRefusesAnotherBatchAndAFolderWithoutOne) {
  auto o = options(2, "r");
  o.resume = true;
  EXPECT_EQ(batch_main(o), 2);  // no batch.json
  o.resume = false;
  o.shard = BatchShard{1, 2};
  ASSERT_EQ(batch_main(o), 1);
  o.resume = true;
  o.runs = 4;
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(batch_main(o), 2);
  EXPECT_NE(::testing::internal::GetCapturedStderr().find(
                "the folder holds another batch: --runs differs (0 and 4)"),
            std::string::npos);
  o.runs = 0;
  o.shard = BatchShard{2, 2};
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(batch_main(o), 2);
  EXPECT_NE(::testing::internal::GetCapturedStderr().find("the shard differs (1/2 and 2/2)"),
            std::string::npos);
  o.shard = BatchShard{1, 2};
  o.jobs = 1;  // how many at a time is not what the batch is
  EXPECT_EQ(batch_main(o), 1);
}

TEST_F(BatchRunner, EveryWayARunEndsBadlyIsAnErrorRowAndTheBatchGoesOn) {
  std::ofstream(dir_ / "errors_run") << kErrorsRun;
  fs::permissions(dir_ / "errors_run", fs::perms::owner_all);
  std::ofstream(dir_ / "e.yaml")
      << "scenarios:\n  - {name: C-1 near, category: C-1, runs: 8, seed: 1}\n";
  auto o = options(2, "errors");
  o.executable = (dir_ / "errors_run").string();
  o.scenarios_file = (dir_ / "e.yaml").string();
  EXPECT_EQ(batch_main(o), 1);
  std::ifstream in(dir_ / "errors" / "results.csv");
  std::string row;
  std::getline(in, row);
  std::vector<std::string> got;  // scenario, category, seed, status, reason
  while (std::getline(in, row)) {
    std::stringstream fields(row);
    std::string f, first;
    for (int i = 0; i < 5 && std::getline(fields, f, ','); ++i) first += (i ? "," : "") + f;
    got.push_back(first);
  }
  const std::vector<std::string> want = {
      "C-1 near,C-1,1,success,",          "C-1 near,C-1,2,error,crashed",
      "C-1 near,C-1,3,error,killed",      "C-1 near,C-1,4,error,killed",
      "C-1 near,C-1,5,error,crashed",     "C-1 near,C-1,6,error,no_summary",
      "C-1 near,C-1,7,error,bad_summary", "C-1 near,C-1,8,error,invalid_world"};
  EXPECT_EQ(got, want);
  std::vector<RunSummary> runs;
  std::ifstream jsonl(dir_ / "errors" / "results.jsonl");
  for (std::string l; std::getline(jsonl, l);) runs.push_back(summary_from_json_line(l));
  ASSERT_EQ(runs.size(), 8u);
  EXPECT_EQ(runs[1].failure_message, "the run was killed by signal 11 (Segmentation fault)");
  EXPECT_EQ(runs[2].failure_message, "the run was killed by signal 9 (Killed)");
  EXPECT_EQ(runs[3].failure_message, "the run was stopped by a signal");
  EXPECT_NE(runs[4].failure_message.find("the run exited 3"), std::string::npos);
  EXPECT_EQ(runs[7].failure_message, "w.yaml:1:1: bad");  // the run's own error is kept
  // None of these is the batch's interruption: it finished.
  EXPECT_TRUE(read_batch_record((dir_ / "errors" / "batch.json").string()).wall_time_s);
}

TEST(BatchProgress, LineShowsCountsAndEta) {
  EXPECT_EQ(progress_line(45, 90, 44, 1, 60.0, 10),
            "[#####-----] 45/90  ok 44  fail 1  elapsed 1m00s  ETA 1m00s");
  EXPECT_EQ(progress_line(0, 9, 0, 0, 0.0, 4), "[----] 0/9  ok 0  fail 0  elapsed 0s  ETA --");
}

}  // namespace
}  // namespace dock6d::tools
