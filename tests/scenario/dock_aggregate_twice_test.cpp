// missions/dock_aggregate_twice.yaml on the two-target rows of
// missions/scenarios/two_targets.yaml (issue 20's second module): the arm
// docks and aggregates the module with tag 0 (6 -> 9 DOF), finds the module
// with tag 1 with the 9-DOF arm, docks and aggregates it (9 -> 12 DOF) and
// moves the 12-DOF arm to its reach pose. One development seed, through the
// real ODE world as a user runs it, judged by the ground-truth evaluator
// (223 s simulated, about 20 s of wall time).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "app/results.hpp"
#include "tests/support/dock6d_cli.hpp"

namespace dock6d {
namespace {

namespace fs = std::filesystem;
const std::string kSrc = DOCK6D_SOURCE_DIR;
const std::string kScenario = kSrc + "/missions/scenarios/two_targets.yaml#twice near";

TEST(DockAggregateTwice, ReachesTwelveDofOnADevelopmentSeed) {
  const fs::path out = testing::scratch_path("scenario", "dock_aggregate_twice_near_1");
  const int rc =
      testing::run_dock6d("run " + kSrc + "/missions/dock_aggregate_twice.yaml --scenario '" +
                          kScenario + "' --seed 1 --out " + out.string());
  const tools::RunSummary s = tools::read_summary_json((out / "summary.json").string());
  EXPECT_EQ(rc, 0) << s.failure_reason << ": " << s.failure_message;
  EXPECT_EQ(s.status, "success") << s.failure_reason << ": " << s.failure_message;
  EXPECT_FALSE(s.unsafe);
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
  // The 9-DOF arm's search saw the second marker and docked with it, and
  // both aggregations (the search-pose move, then the reach) ran to their end.
  EXPECT_NE(trace.find("\"/sequence/aggregate[3]\",\"status\":\"SUCCESS\""), std::string::npos)
      << "the first aggregate did not succeed";
  EXPECT_NE(trace.find("\"/sequence/recover[5]\",\"status\":\"SUCCESS\""), std::string::npos)
      << "the 9-DOF arm did not dock with the second module";
  EXPECT_NE(trace.find("\"/sequence/aggregate[7]\",\"status\":\"SUCCESS\""), std::string::npos)
      << "the 12-DOF reach did not succeed";
}

// The search pose of the branch before (the first six joints as the 6-DOF
// search pose, the new module bent aside): no way there keeps the reach
// planner's limits, and the planner's own goal for the same end-dock pose
// moves the camera (it sits on the arm's own end module) by 94 mm. It is
// refused at planning, at 95 s simulated; it used to search blind from there
// until the 1800 s ran out (final_dof 9, marker_not_found).
TEST(DockAggregateTwice, ASearchPoseTheCameraCannotKeepIsRefusedAtPlanning) {
  const fs::path out = testing::scratch_path("scenario", "dock_aggregate_twice_old_pose");
  fs::create_directories(out);
  std::string mission = testing::read_text(kSrc + "/missions/dock_aggregate_twice.yaml");
  const std::string pose = "search_pose_deg: [-89, -10, 87, 64, 102, 17, -20, 0, 0]";
  const std::string via = "search_via_deg: [-23, -75, -75, 52, -10, -2, -20, 0, 0]";
  ASSERT_NE(mission.find(pose), std::string::npos);
  ASSERT_NE(mission.find(via), std::string::npos);
  mission.replace(mission.find(pose), pose.size(),
                  "search_pose_deg: [-60, 0, 85, 60, 0, -85, 20, 0, 90]");
  mission.replace(mission.find(via), via.size(), "path: \"{path}\"");
  const fs::path file = out / "old_pose.yaml";
  std::ofstream(file) << mission;
  testing::run_dock6d("run " + file.string() + " --scenario '" + kScenario + "' --seed 1 --out " +
                      (out / "run").string());
  const tools::RunSummary s = tools::read_summary_json((out / "run" / "summary.json").string());
  EXPECT_EQ(s.failure_reason, "ik_unreachable") << s.failure_message;
  EXPECT_NE(s.failure_message.find("puts the camera"), std::string::npos) << s.failure_message;
  EXPECT_LT(s.sim_time_s, 100.0);
  EXPECT_TRUE(s.docked);
}

}  // namespace
}  // namespace dock6d
