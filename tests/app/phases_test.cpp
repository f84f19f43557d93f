// Where the time goes (app/phases.hpp): leaf nodes' running time from a
// trace, and the table `dock6d phases` prints over batch and run folders.
#include "app/phases.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "app/batch.hpp"
#include "app/results.hpp"
#include "tests/support/dock6d_cli.hpp"

namespace dock6d::tools {
namespace {

namespace fs = std::filesystem;

// A trace as the executive writes it: search 0..2 s, center 2..5 s, a
// retry's locate halted at 6 s, a log leaf that succeeds at once, a safety
// line, and a dock still running at the end (the run's 9 s).
const char* kTrace =
    R"({"t":0,"node":"/sequence/search[0]","status":"RUNNING"}
{"t":0,"node":"/sequence","status":"RUNNING"}
{"t":2,"node":"/sequence/search[0]","status":"SUCCESS"}
{"t":2,"node":"/sequence/center[1]","status":"RUNNING"}
{"t":5,"node":"/sequence/center[1]","status":"SUCCESS"}
{"t":5,"node":"/sequence/locate[2]","status":"RUNNING"}
{"t":5.5,"node":"/safety/rig_speed","status":"FAILURE"}
{"t":6,"node":"/sequence/locate[2]","status":"IDLE","halted":true}
{"t":6,"node":"/sequence/log[3]","status":"SUCCESS"}
{"t":6.5,"node":"/sequence/locate[2]","status":"RUNNING"}
{"t":7,"node":"/sequence/locate[2]","status":"SUCCESS"}
{"t":7,"node":"/sequence/dock[4]","status":"RUNNING"}
)";

double seconds_of(const NodeSeconds& s, const std::string& type) {
  for (const auto& [t, v] : s)
    if (t == type) return v;
  return -1;
}

TEST(LeafSeconds, EachLeafRunsFromItsRunningToItsEndAndTheLastUntilTheRunsEnd) {
  const NodeSeconds s = leaf_seconds(kTrace, 9.0);
  ASSERT_EQ(s.size(), 5u);
  EXPECT_EQ(s[0].first, "search");  // in the order they first ran
  EXPECT_DOUBLE_EQ(seconds_of(s, "search"), 2.0);
  EXPECT_DOUBLE_EQ(seconds_of(s, "center"), 3.0);
  EXPECT_DOUBLE_EQ(seconds_of(s, "locate"), 1.5);  // 5..6 halted, 6.5..7
  EXPECT_DOUBLE_EQ(seconds_of(s, "log"), 0.0);
  EXPECT_DOUBLE_EQ(seconds_of(s, "dock"), 2.0);  // still running at 9 s
  EXPECT_EQ(seconds_of(s, "sequence"), -1);      // not a leaf
  EXPECT_EQ(seconds_of(s, "rig_speed"), -1);     // the envelope is no node
}

TEST(LeafSeconds, ANodeWhoseNameExtendsAnothersIsNotTakenForItsChild) {
  // "/s/a" has a child; "/s/a-b" sorts between them and is a leaf of its own.
  const NodeSeconds s = leaf_seconds(
      R"({"t":0,"node":"/s/a","status":"RUNNING"}
{"t":0,"node":"/s/a-b","status":"RUNNING"}
{"t":0,"node":"/s/a/c[0]","status":"RUNNING"}
{"t":1,"node":"/s/a-b","status":"SUCCESS"}
{"t":4,"node":"/s/a/c[0]","status":"SUCCESS"}
)",
      4.0);
  EXPECT_DOUBLE_EQ(seconds_of(s, "a-b"), 1.0);
  EXPECT_DOUBLE_EQ(seconds_of(s, "c"), 4.0);
  EXPECT_EQ(seconds_of(s, "a"), -1);
}

TEST(LeafSeconds, ALineThatIsNotATraceLineIsAnErrorNamingIt) {
  try {
    leaf_seconds("{\"t\":0,\"node\":\"/a\",\"status\":\"RUNNING\"}\nnot json\n", 1);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("trace line 2"), std::string::npos) << e.what();
  }
}

// A run folder as `dock6d run` leaves it: summary.json and trace.jsonl.
void write_run(const fs::path& dir, const std::string& scenario, std::uint64_t seed,
               const std::string& status, double sim_time_s) {
  fs::create_directories(dir);
  RunSummary s;
  s.scenario = scenario;
  s.seed = seed;
  s.status = status;
  s.sim_time_s = sim_time_s;
  write_summary_json((dir / "summary.json").string(), s);
  std::ofstream(dir / "trace.jsonl") << kTrace;
}

TEST(PhaseTable, MeansPerRowOverABatchsRunsWithTheTimeInNoLeafAsBetween) {
  const fs::path batch = testing::scratch_path("phases", "batch");
  fs::create_directories(batch / "runs");
  std::ofstream jsonl(batch / "results.jsonl");
  // Row A: two runs of 9 s and 11 s; row B: one run of 10 s that failed.
  const struct {
    const char* scenario;
    std::uint64_t seed;
    const char* status;
    double t;
  } runs[] = {{"A x", 1, "success", 9}, {"A x", 2, "success", 11}, {"B", 3, "failure", 10}};
  // batch.json says where each run's folder is (here not the usual names).
  BatchRecord record;
  record.plan_runs = 3;
  record.wall_time_s = 1.0;
  for (const auto& r : runs) {
    const std::string dir = "runs/r" + std::to_string(record.planned.size());
    record.planned.push_back({record.planned.size(), r.scenario, r.seed, dir});
    write_run(batch / dir, r.scenario, r.seed, r.status, r.t);
    jsonl << summary_json_line(read_summary_json((batch / dir / "summary.json").string())) << "\n";
  }
  jsonl.close();
  write_batch_record((batch / "batch.json").string(), record);
  const std::string table = phase_table({batch});
  // Leaves 2 + 3 + 1.5 + 0 s, dock to the run's end: A's dock 2 and 4 s.
  EXPECT_NE(table.find("| row | runs | search | center | locate | log | dock | between | run |"),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("| A x | 2 | 2.0 | 3.0 | 1.5 | 0.0 | 3.0 | 0.5 | 10.0 |"), std::string::npos)
      << table;
  EXPECT_NE(table.find("| B | 1 | 2.0 | 3.0 | 1.5 | 0.0 | 3.0 | 0.5 | 10.0 |"), std::string::npos)
      << table;
  EXPECT_NE(table.find("| **all** | 3 |"), std::string::npos) << table;
  // --status success leaves B out, and with it the all row.
  const std::string ok = phase_table({batch}, {"success"});
  EXPECT_EQ(ok.find("| B |"), std::string::npos) << ok;
  EXPECT_EQ(ok.find("**all**"), std::string::npos) << ok;
  fs::remove_all(batch);
}

TEST(PhaseTable, RunFoldersAndBadFoldersAreToldApart) {
  const fs::path run = testing::scratch_path("phases", "run");
  write_run(run, "C-1 near", 1001, "success", 9);
  EXPECT_NE(phase_table({run}).find("| C-1 near | 1 | 2.0 |"), std::string::npos);
  EXPECT_THROW(phase_table({run}, {"failure"}), std::runtime_error);  // no runs left
  const fs::path empty = testing::scratch_path("phases", "empty");
  fs::create_directories(empty);
  try {
    phase_table({empty});
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(empty.string() + ": neither a batch folder"),
              std::string::npos)
        << e.what();
  }
  // The command: exit 2 with the reason, for a folder and for a status.
  EXPECT_EQ(testing::run_dock6d("phases " + empty.string()), 2);
  EXPECT_EQ(testing::run_dock6d("phases " + run.string() + " --status docked"), 2);
  EXPECT_EQ(testing::run_dock6d("phases " + run.string()), 0);
  fs::remove_all(run);
  fs::remove_all(empty);
}

}  // namespace
}  // namespace dock6d::tools
