// dock6d batch's runner: job plan, child processes J at a time, a crashing
// child is an error row, results in the same order whatever J, SIGTERM
// stops the batch.
#include "app/batch.hpp"

#include <gtest/gtest.h>
#include <pthread.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <thread>

namespace dock6d::tools {
namespace {

namespace fs = std::filesystem;

const char* kScenarios = R"(scenarios:
  - {name: C-1 near, category: C-1, runs: 3, seed: 1}
  - {name: C-2 left, category: C-2, runs: 2, seed: 10}
)";

// A stand-in for `dock6d run`: writes a summary from its arguments; seed 2
// crashes, seed 11 fails with dock_miss.
const char* kFakeRun = R"(#!/bin/sh
# argv: run MISSION --scenario S#NAME --seed N --out DIR
seed="$6"; out="$8"
case "$seed" in
  2) kill -SEGV $$ ;;
  11) status=failure; reason=dock_miss ;;
  *) status=success; reason= ;;
esac
mkdir -p "$out"
printf '{"mission":"m","scenario":"x","seed":%s,"status":"%s","failure_reason":"%s","sim_time_s":%s.5,"docked":true,"lifted":true,"time_to_dock_s":4}\n' "$seed" "$status" "$reason" "$seed" > "$out/summary.json"
exit 0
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
  }
  void TearDown() override { fs::remove_all(dir_); }

  BatchOptions options(int jobs, const std::string& out) {
    BatchOptions o;
    o.executable = (dir_ / "fake_run").string();
    o.mission = (dir_ / "m.yaml").string();
    o.scenarios_file = (dir_ / "s.yaml").string();
    o.out_dir = (dir_ / out).string();
    o.jobs = jobs;
    return o;
  }

  // results.csv without the wall-time column, which is the only thing that
  // may differ between job counts.
  std::string csv_without_wall_time(const std::string& out) {
    std::ifstream in(dir_ / out / "results.csv");
    std::string line, all;
    while (std::getline(in, line)) {
      std::stringstream ss(line);
      std::string field, kept;
      for (int col = 0; std::getline(ss, field, ','); ++col)
        if (col != 6) kept += field + ",";
      all += kept + "\n";
    }
    return all;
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
  const std::string one = csv_without_wall_time("j1");
  EXPECT_EQ(one, csv_without_wall_time("j3"));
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
  const pthread_t batch_thread = pthread_self();
  std::thread stopper([&] {
    const fs::path second = fs::path(jobs[1].out_dir) / "run.log";
    for (int i = 0; i < 500 && !fs::exists(second); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    pthread_kill(batch_thread, SIGTERM);
  });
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

TEST(BatchProgress, LineShowsCountsAndEta) {
  EXPECT_EQ(progress_line(45, 90, 44, 1, 60.0, 10),
            "[#####-----] 45/90  ok 44  fail 1  elapsed 1m00s  ETA 1m00s");
  EXPECT_EQ(progress_line(0, 9, 0, 0, 0.0, 4), "[----] 0/9  ok 0  fail 0  elapsed 0s  ETA --");
}

}  // namespace
}  // namespace dock6d::tools
