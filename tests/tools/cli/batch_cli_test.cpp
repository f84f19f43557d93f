// `dock6d batch --shard/--resume` and `dock6d merge` as a user runs them,
// on real runs: a bad --shard is exit 2; a batch stopped by SIGTERM and
// resumed gives the uninterrupted batch's results without running its
// finished runs again; its shards merged give the whole batch's results.
// The runs are short (a 4 s simulated time limit) but real `dock6d run`s.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/support/dock6d_cli.hpp"
#include "tests/tools/cli/cli_run.hpp"

namespace dock6d::testing {
namespace {

namespace fs = std::filesystem;

class BatchCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(scratch_path("batch_cli", "t"));
    fs::create_directories(*dir_);
    std::ofstream(*dir_ / "tiny.yaml") << tiny_table1(3);
  }
  static void TearDownTestSuite() {
    fs::remove_all(dir_->parent_path());
    delete dir_;
  }

  // The batch command on the tiny table, one run at a time, plus `more`.
  static std::string batch(const std::string& more) {
    return "batch " + std::string(DOCK6D_SOURCE_DIR) + "/missions/dock.yaml --scenarios " +
           (*dir_ / "tiny.yaml").string() + " --jobs 1 " + more;
  }
  static std::string out(const std::string& name) { return (*dir_ / name).string(); }

  // The uninterrupted batch, run once for the tests that compare with it.
  static void whole_batch() {
    static bool done = false;
    if (done) return;
    ASSERT_EQ(dock6d_cli(batch("--out " + out("whole"))).code, 1);  // the runs time out
    done = true;
  }

  static fs::path* dir_;
};

fs::path* BatchCli::dir_ = nullptr;

TEST_F(BatchCli, BadShardIsExitTwo) {
  for (const char* bad : {"0/2", "3/2", "1/0", "two", "2", "-1/2", "1/2/3"}) {
    const CliRun r = dock6d_cli(batch(std::string("--shard ") + bad + " --out " + out("bad")));
    EXPECT_EQ(r.code, 2) << bad << "\n" << r.out;
    EXPECT_NE(r.out.find(std::string("'") + bad + "'"), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(*dir_ / "bad"));  // nothing ran
  }
  EXPECT_NE(dock6d_cli(batch("--shard 3/2 --out " + out("bad"))).out.find("K must be from 1 to N"),
            std::string::npos);
  EXPECT_EQ(dock6d_cli(batch("--out " + out("a") + " --resume " + out("b"))).code, 2);
  EXPECT_EQ(dock6d_cli(batch("--resume " + out("never_ran"))).code, 2);
  EXPECT_EQ(dock6d_cli("merge " + out("x")).code, 2);  // --out is required
  const CliRun r = dock6d_cli("merge " + out("nothing_here") + " --out " + out("m"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("not a dock6d batch folder"), std::string::npos) << r.out;
}

TEST_F(BatchCli, SigtermedBatchResumedIsTheUninterruptedBatch) {
  whole_batch();
  const std::string stopped = out("stopped");
  // `dock6d batch` in a child of its own, stopped once its second run has
  // started (that run's folder has its first summary).
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string cmd = std::string(DOCK6D_BINARY) + " " + batch("--out " + stopped) + " > '" +
                            stopped + ".log' 2>&1";
    execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  const fs::path second = fs::path(stopped) / "runs" / "C-2_left_3001" / "summary.json";
  const auto start = std::chrono::steady_clock::now();
  while (!fs::exists(second) && std::chrono::steady_clock::now() - start < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_TRUE(fs::exists(second)) << read_text(stopped + ".log");
  kill(pid, SIGTERM);
  int status = 0;
  for (int i = 0; i < 3000 && waitpid(pid, &status, WNOHANG) == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (waitpid(pid, &status, WNOHANG) == 0) {  // still running after 30 s: a hang
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    FAIL() << "the batch did not stop on SIGTERM";
  }
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  const std::string log = read_text(stopped + ".log");
  EXPECT_NE(log.find("dock6d batch: interrupted, "), std::string::npos) << log;
  const std::string partial = results_without_wall_time(out("stopped"));
  EXPECT_NE(partial.find("C-2 right,C-2,4001,error,interrupted,"), std::string::npos) << partial;
  EXPECT_NE(partial, results_without_wall_time(out("whole")));
  const std::string first_summary =
      read_text(fs::path(stopped) / "runs" / "C-1_near_1001" / "summary.json");
  ASSERT_NE(first_summary.find("\"status\": \"failure\""), std::string::npos) << first_summary;

  const CliRun resumed = dock6d_cli(batch("--resume " + stopped));
  EXPECT_EQ(resumed.code, 1) << resumed.out;
  EXPECT_NE(resumed.out.find("resuming " + stopped + ": "), std::string::npos) << resumed.out;
  EXPECT_EQ(results_without_wall_time(out("stopped")), results_without_wall_time(out("whole")));
  EXPECT_EQ(summary_without_wall_time(out("stopped")), summary_without_wall_time(out("whole")));
  // The run that had finished was kept, not run again (its wall time would differ).
  EXPECT_EQ(read_text(fs::path(stopped) / "runs" / "C-1_near_1001" / "summary.json"),
            first_summary);
}

TEST_F(BatchCli, MergedShardsAreTheWholeBatch) {
  whole_batch();
  ASSERT_EQ(dock6d_cli(batch("--shard 1/2 --out " + out("shard1"))).code, 1);
  ASSERT_EQ(dock6d_cli(batch("--shard 2/2 --out " + out("shard2"))).code, 1);
  EXPECT_TRUE(fs::exists(*dir_ / "shard1" / "runs" / "C-2_right_4001"));
  EXPECT_FALSE(fs::exists(*dir_ / "shard1" / "runs" / "C-2_left_3001"));
  EXPECT_TRUE(fs::exists(*dir_ / "shard2" / "runs" / "C-2_left_3001"));
  const CliRun m =
      dock6d_cli("merge " + out("shard2") + " " + out("shard1") + " --out " + out("merged"));
  EXPECT_EQ(m.code, 1) << m.out;  // the runs time out
  EXPECT_NE(m.out.find("dock6d merge: 2 shards, 0/3 runs succeeded"), std::string::npos) << m.out;
  EXPECT_EQ(results_without_wall_time(out("merged")), results_without_wall_time(out("whole")));
  EXPECT_EQ(summary_without_wall_time(out("merged")), summary_without_wall_time(out("whole")));
  // A shard of another batch (other --runs) is refused.
  ASSERT_EQ(dock6d_cli(batch("--runs 2 --shard 6/6 --out " + out("other"))).code, 1);
  const CliRun refused =
      dock6d_cli("merge " + out("shard1") + " " + out("other") + " --out " + out("m2"));
  EXPECT_EQ(refused.code, 2);
  EXPECT_NE(refused.out.find("hold shards of different batches: --runs differs (0 and 2)"),
            std::string::npos)
      << refused.out;
}

}  // namespace
}  // namespace dock6d::testing
