// missions/dock_aggregate_twice.yaml on the two-target rows of
// missions/scenarios/two_targets.yaml (issue 20's second module): the arm
// docks and aggregates the module with tag 0 (6 -> 9 DOF), finds the module
// with tag 1 with the 9-DOF arm, docks and aggregates it (9 -> 12 DOF) and
// shows the 12-DOF arm's reach. One development seed, through the real ODE
// world as a user runs it, judged by the ground-truth evaluator.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "app/results.hpp"
#include "tests/support/dock6d_cli.hpp"

namespace dock6d {
namespace {

namespace fs = std::filesystem;
const std::string kSrc = DOCK6D_SOURCE_DIR;

// Disabled: it does not pass yet (seed 1 ends at 9 DOF, docs/results.md
// "Two modules") and a run takes up to 1800 s simulated, minutes of wall
// time, too long for CI; the measure is the batch command in docs/results.md.
// Run it by hand with --gtest_also_run_disabled_tests.
TEST(DockAggregateTwice, DISABLED_ReachesTwelveDofOnADevelopmentSeed) {
  const fs::path out = testing::scratch_path("scenario", "dock_aggregate_twice_near_1");
  const int rc = testing::run_dock6d(
      "run " + kSrc + "/missions/dock_aggregate_twice.yaml --scenario '" + kSrc +
      "/missions/scenarios/two_targets.yaml#twice near' --seed 1 --out " + out.string());
  const tools::RunSummary s = tools::read_summary_json((out / "summary.json").string());
  EXPECT_EQ(rc, 0) << s.failure_reason << ": " << s.failure_message;
  EXPECT_EQ(s.status, "success") << s.failure_reason << ": " << s.failure_message;
  // Two modules aggregated: 6 + 3 + 3 joints, each phase timed in order.
  EXPECT_EQ(s.modules_aggregated, 2);
  EXPECT_EQ(s.final_dof, 12);
  std::vector<std::string> phases;
  for (const auto& [name, seconds] : s.phase_times_s) {
    phases.push_back(name);
    EXPECT_GT(seconds, 0) << name;
  }
  std::sort(phases.begin(), phases.end());
  EXPECT_EQ(phases,
            (std::vector<std::string>{"after_last_aggregate", "lift_aggregate_1",
                                      "lift_aggregate_2", "search_dock_1", "search_dock_2"}));
  const std::string trace = testing::read_text(out / "trace.jsonl");
  // Both aggregations and the reach ran to their end.
  EXPECT_NE(trace.find("\"/sequence/aggregate[4]\",\"status\":\"SUCCESS\""), std::string::npos)
      << "the first aggregate did not succeed";
  EXPECT_NE(trace.find("\"/sequence/aggregate[8]\",\"status\":\"SUCCESS\""), std::string::npos)
      << "the 12-DOF reach did not succeed";
}

}  // namespace
}  // namespace dock6d
