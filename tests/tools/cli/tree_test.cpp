// tools/cli/tree.cpp with --trace: a trace of another mission is refused
// (exit 2), and the view counts each node's outcomes, so three failures
// then a success do not read as one SUCCESS.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "tests/support/dock6d_cli.hpp"
#include "tests/tools/cli/cli_run.hpp"

namespace dock6d::testing {
namespace {

namespace fs = std::filesystem;
const std::string kSrc = DOCK6D_SOURCE_DIR;

// A fallback that fails on three ticks' runs and then succeeds (retried).
const char* kThreeMisses = R"(mission: three-misses
blackboard: {looks: 0}
tree:
  retry:
    attempts: 5
    child:
      fallback:
        - sequence:
            - increment: {key: looks}
            - check: {key: "{looks}", op: ge, value: 4}
        - fail: {code: dock_miss, message: missed}
)";

std::string line_of(const std::string& text, const std::string& start) {
  std::stringstream in(text);
  for (std::string l; std::getline(in, l);)
    if (l.rfind(start, 0) == 0) return l;
  return "";
}

TEST(TreeCommand, TraceShowsCountsPerNode) {
  const fs::path dir = scratch_path("tree_cli", "counts");
  fs::create_directories(dir);
  std::ofstream(dir / "m.yaml") << kThreeMisses;
  ASSERT_EQ(
      dock6d_cli("run " + (dir / "m.yaml").string() + " --out " + (dir / "run").string()).code, 0);
  const CliRun r = dock6d_cli("tree " + (dir / "m.yaml").string() + " --trace " +
                              (dir / "run" / "trace.jsonl").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string fallback = line_of(r.out, "`-- fallback");
  EXPECT_NE(fallback.find("SUCCESS"), std::string::npos) << r.out;
  EXPECT_NE(fallback.find("ticks 4 running 0 success 1 failure 3 halts 0"), std::string::npos)
      << r.out;
  // Without counts.jsonl the trace's status changes are counted.
  fs::remove(dir / "run" / "counts.jsonl");
  const CliRun from_trace = dock6d_cli("tree " + (dir / "m.yaml").string() + " --trace " +
                                       (dir / "run" / "trace.jsonl").string());
  ASSERT_EQ(from_trace.code, 0) << from_trace.out;
  EXPECT_NE(line_of(from_trace.out, "`-- fallback").find("success 1 failure 3"), std::string::npos)
      << from_trace.out;
}

TEST(TreeCommand, TraceOfAnotherMissionIsRefused) {
  const fs::path dir = scratch_path("tree_cli", "other");
  const std::string demo = kSrc + "/missions/demo_executive.yaml";
  ASSERT_EQ(dock6d_cli("run " + demo + " --out " + dir.string()).code, 0);
  const std::string trace = (dir / "trace.jsonl").string();
  EXPECT_EQ(dock6d_cli("tree " + demo + " --trace " + trace).code, 0);
  const CliRun other =
      dock6d_cli("tree " + kSrc + "/missions/testdata/failing.yaml --trace " + trace);
  EXPECT_EQ(other.code, 2) << other.out;
  EXPECT_NE(other.out.find("the trace is of mission " + demo), std::string::npos) << other.out;
  // An edited copy of the same file is another tree.
  const fs::path edited = dir.parent_path() / "edited.yaml";
  std::string text = read_text(demo);
  text.replace(text.find("duration_s: 0.5"), 15, "duration_s: 0.6");
  std::ofstream(edited) << text;
  EXPECT_EQ(dock6d_cli("tree " + edited.string() + " --trace " + trace).code, 2);
}

}  // namespace
}  // namespace dock6d::testing
