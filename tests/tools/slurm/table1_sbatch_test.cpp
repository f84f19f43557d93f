// tools/slurm/table1.sbatch on a real Slurm: a one-node cluster stood up on
// loopback in a scratch folder (tools/slurm/local_cluster: munged with its
// own key and socket, slurmctld, slurmd), the script submitting a 2-task
// array of a 2-row batch and the dependent merge job, and the merged
// results compared with the same batch run whole, in one folder. Every wait
// is bounded; the cluster is stopped whatever happens in the test.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/support/dock6d_cli.hpp"

namespace dock6d::testing {
namespace {

namespace fs = std::filesystem;
const std::string kSrc = DOCK6D_SOURCE_DIR;

class Table1Sbatch : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = scratch_path("slurm", "t");
    fs::create_directories(dir_);
    cluster_ = dir_ / "cluster";
    const ShellRun up =
        run_shell("timeout 60 " + kSrc + "/tools/slurm/local_cluster start " + cluster_.string());
    ASSERT_EQ(up.code, 0) << up.out;
    started_ = true;
  }
  void TearDown() override {
    if (fs::exists(cluster_)) {
      std::vector<pid_t> daemons;
      for (const char* name : {"munged.pid", "slurmctld.pid", "slurmd.pid"}) {
        std::ifstream in(cluster_ / name);
        pid_t pid = 0;
        if (in >> pid && pid > 0) daemons.push_back(pid);
      }
      const ShellRun down =
          run_shell("timeout 60 " + kSrc + "/tools/slurm/local_cluster stop " + cluster_.string());
      EXPECT_EQ(down.code, 0) << down.out;
      if (started_) {
        EXPECT_EQ(daemons.size(), 3u);
      }
      for (pid_t pid : daemons) EXPECT_NE(kill(pid, 0), 0) << "daemon " << pid << " still runs";
    }
    fs::remove_all(dir_.parent_path());
  }

  // `scontrol` on the test's cluster.
  ShellRun slurm(const std::string& command) const {
    return run_shell("SLURM_CONF='" + cluster_.string() + "/slurm.conf' timeout 20 " + command);
  }

  // A job's state once it has ended (COMPLETED, FAILED, ...), or "" after
  // `seconds` of waiting.
  std::string wait_for_end(const std::string& job, int seconds) const {
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
    const std::regex state(R"(JobState=([A-Z_]+))");
    while (std::chrono::steady_clock::now() < until) {
      const ShellRun s = slurm("scontrol -o show job " + job);
      std::smatch m;
      if (std::regex_search(s.out, m, state)) {
        const std::string st = m[1];
        if (st != "PENDING" && st != "RUNNING" && st != "CONFIGURING" && st != "COMPLETING")
          return st;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
    }
    return "";
  }

  fs::path dir_, cluster_;
  bool started_ = false;
};

TEST_F(Table1Sbatch, ArrayOfShardsMergedIsTheWholeBatch) {
  std::ofstream(dir_ / "tiny.yaml") << tiny_table1(2);
  const std::string mission = kSrc + "/missions/dock.yaml";
  const std::string scenarios = (dir_ / "tiny.yaml").string();
  // The whole batch, in one folder, as the tasks run theirs (one run at a time).
  const fs::path whole = dir_ / "whole";
  ASSERT_EQ(run_dock6d("batch " + mission + " --scenarios " + scenarios + " --jobs 1 --out " +
                       whole.string()),
            1);  // the runs time out

  const fs::path out = dir_ / "table1";
  const ShellRun submit =
      run_shell("cd '" + dir_.string() + "' && SLURM_CONF='" + cluster_.string() +
                "/slurm.conf' SHARDS=2 OUT='" + out.string() + "' DOCK6D='" + DOCK6D_BINARY +
                "' MISSION='" + mission + "' SCENARIOS='" + scenarios + "' timeout 30 " + kSrc +
                "/tools/slurm/table1.sbatch");
  ASSERT_EQ(submit.code, 0) << submit.out;
  std::smatch ids;
  ASSERT_TRUE(
      std::regex_search(submit.out, ids, std::regex(R"(array job (\d+) .* merge job (\d+))")))
      << submit.out;
  const std::string array = ids[1], merge = ids[2];

  const std::string merged_state = wait_for_end(merge, 90);
  ASSERT_EQ(merged_state, "COMPLETED")
      << "merge job " << merge << "\n"
      << slurm("scontrol -o show job " + array).out << read_text(out / "slurm" / "shard-1.out")
      << read_text(out / "slurm" / "shard-2.out") << read_text(out / "slurm" / "merge.out");
  // Both tasks ran, each its own shard.
  for (const char* task : {"1", "2"}) {
    EXPECT_EQ(wait_for_end(array + "_" + task, 5), "COMPLETED") << task;
    EXPECT_NE(read_text(out / ("shard-" + std::string(task)) / "summary.md")
                  .find("--shard " + std::string(task) + "/2`"),
              std::string::npos);
  }
  EXPECT_TRUE(fs::exists(out / "shard-1" / "runs" / "C-1_near_1001" / "summary.json"));
  EXPECT_TRUE(fs::exists(out / "shard-2" / "runs" / "C-2_left_3001" / "summary.json"));
  EXPECT_FALSE(fs::exists(out / "shard-1" / "runs" / "C-2_left_3001"));
  EXPECT_NE(read_text(out / "slurm" / "merge.out").find("dock6d merge: 2 shards, 0/2 runs"),
            std::string::npos)
      << read_text(out / "slurm" / "merge.out");

  const std::string merged_csv = results_without_wall_time(out);
  EXPECT_NE(merged_csv.find("C-2 left,C-2,3001,failure,timeout,"), std::string::npos) << merged_csv;
  EXPECT_EQ(merged_csv, results_without_wall_time(whole));
  EXPECT_EQ(summary_without_wall_time(out), summary_without_wall_time(whole));
}

}  // namespace
}  // namespace dock6d::testing
