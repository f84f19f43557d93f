// The docking missions' structure, with the skill nodes replaced by scripted
// stand-ins (executive/testing/harness.hpp): recovery by cause, the reactive
// re-search when the rig drifts (target_in_view fails during execute), and
// that every skill node type is declared with its parameters.
#include <gtest/gtest.h>

#include <algorithm>

#include "executive/builtin_nodes.hpp"
#include "executive/testing/harness.hpp"
#include "skills/skill_nodes.hpp"

namespace dock6d {
namespace {

using exec::Status;
using exec::testing::MissionHarness;

MissionHarness make_harness() {
  return MissionHarness([](exec::Registry& r) {
    exec::register_builtin_nodes(r);
    skills::register_skill_nodes(r, skills::unbound_skill_context());
  });
}

const std::string kDock = std::string(DOCK6D_SOURCE_DIR) + "/missions/dock.yaml";
const std::string kAggregate = std::string(DOCK6D_SOURCE_DIR) + "/missions/dock_and_aggregate.yaml";

void script_all_success(MissionHarness& h) {
  for (const char* t : {"stow", "search", "center", "locate", "plan_dock", "target_in_view",
                        "view_target", "execute", "dock", "lift", "aggregate"})
    h.script(t, "SUCCESS");
}

TEST(DockMissions, HappyPathVisitsAlgorithmOneInOrder) {
  MissionHarness h = make_harness();
  script_all_success(h);
  h.script("search", "RUNNING x3, SUCCESS");
  h.script("execute", "RUNNING x2, SUCCESS");
  const exec::RunResult r = h.run_file(kDock);
  EXPECT_EQ(r.status, Status::kSuccess);
  std::vector<std::string> order;
  for (const auto& e : h.trace().entries()) {
    if (e.status != Status::kSuccess) continue;
    const std::string leaf = e.node.substr(e.node.rfind('/') + 1);
    order.push_back(leaf.substr(0, leaf.find('[')));
  }
  const std::vector<std::string> leaves = {"stow",    "search",    "center",
                                           "locate",  "plan_dock", "target_in_view",
                                           "execute", "dock",      "lift"};
  std::vector<std::string> seen;
  for (const auto& o : order)
    if (std::find(leaves.begin(), leaves.end(), o) != leaves.end() &&
        std::find(seen.begin(), seen.end(), o) == seen.end())
      seen.push_back(o);
  EXPECT_EQ(seen, leaves);
}

TEST(DockMissions, DriftDuringExecuteHaltsItAndSearchesAgain) {
  MissionHarness h = make_harness();
  script_all_success(h);
  // The rig drifts on the 2nd tick of the first execution: target_in_view
  // fails, execute is halted, the attempt fails and the retry searches again.
  h.script("target_in_view", "SUCCESS x2, FAILURE check_failed, SUCCESS");
  h.script("execute", "RUNNING x5, SUCCESS");
  const exec::RunResult r = h.run_file(kDock);
  EXPECT_EQ(r.status, Status::kSuccess);
  EXPECT_EQ(h.stats("execute").halts, 1);
  EXPECT_EQ(h.stats("search").starts, 2);
  EXPECT_EQ(h.stats("dock").starts, 1);
}

TEST(DockMissions, DockMissIsRetriedThenFailsWithItsCode) {
  MissionHarness h = make_harness();
  script_all_success(h);
  h.script("dock", "FAILURE dock_miss outside the capture envelope");
  const exec::RunResult r = h.run_file(kDock);
  EXPECT_EQ(r.status, Status::kFailure);
  EXPECT_EQ(r.reason.code, "dock_miss");
  EXPECT_EQ(h.stats("dock").starts, 4);  // retry attempts: 4
  EXPECT_EQ(h.stats("lift").starts, 0);
}

// How often the recovery for `code` ran (its log node succeeded).
long recoveries(const MissionHarness& h, const std::string& code) {
  long n = 0;
  for (const auto& l : h.trace().lines_for("log[" + code + "]"))
    if (l.ends_with(" SUCCESS")) ++n;
  return n;
}

// Recovery by cause (missions/dock.yaml's recover): each code has its own
// recovery, which logs why, and the attempt runs again from the top.
TEST(DockMissions, TargetLostRecoversWithItsOwnRecoveryAndSearchesAgain) {
  MissionHarness h = make_harness();
  script_all_success(h);
  h.script("center", "FAILURE target_lost the marker left the view, SUCCESS");
  const exec::RunResult r = h.run_file(kDock);
  EXPECT_EQ(r.status, Status::kSuccess);
  EXPECT_EQ(recoveries(h, "target_lost"), 1);
  EXPECT_EQ(recoveries(h, "failure"), 0);
  EXPECT_EQ(h.stats("search").starts, 2);
  EXPECT_EQ(h.stats("stow").starts, 2);  // backs out before the new search
}

TEST(DockMissions, IkUnreachableRecentresAndReplans) {
  MissionHarness h = make_harness();
  script_all_success(h);
  h.script_path("plan_dock", "/sequence/recover[0]/sequence/plan_dock[4]",
                "FAILURE ik_unreachable no solution, SUCCESS");
  const exec::RunResult r = h.run_file(kDock);
  EXPECT_EQ(r.status, Status::kSuccess);
  EXPECT_EQ(recoveries(h, "ik_unreachable"), 1);
  EXPECT_EQ(h.stats("center").starts, 2);
  EXPECT_EQ(h.stats("/sequence/recover[0]/sequence/plan_dock[4]").starts, 2);
}

TEST(DockMissions, ADriftUnderTheTransitIsTreatedAsTargetLost) {
  MissionHarness h = make_harness();
  script_all_success(h);
  h.script("target_in_view", "SUCCESS x2, FAILURE check_failed, SUCCESS");
  h.script("execute", "RUNNING x5, SUCCESS");
  EXPECT_EQ(h.run_file(kDock).status, Status::kSuccess);
  EXPECT_EQ(recoveries(h, "check_failed"), 1);
}

TEST(DockMissions, AModuleDeadStopsAtOnceWithoutAnotherAttempt) {
  MissionHarness h = make_harness();
  script_all_success(h);
  h.script("execute", "RUNNING x2, FAILURE module_dead joint 3 silent");
  const exec::RunResult r = h.run_file(kDock);
  EXPECT_EQ(r.status, Status::kFailure);
  EXPECT_EQ(r.reason.code, "module_dead");
  EXPECT_EQ(h.stats("execute").starts, 1);
  EXPECT_EQ(h.stats("search").starts, 1);
  EXPECT_EQ(h.stats("dock").starts, 0);
  for (const std::string& m : {kDock, kAggregate}) {
    MissionHarness again = make_harness();
    script_all_success(again);
    again.script("dock", "FAILURE module_dead the latch module is silent");
    EXPECT_EQ(again.run_file(m).reason.code, "module_dead") << m;
    EXPECT_EQ(again.stats("dock").starts, 1) << m;
  }
}

TEST(DockMissions, AggregateComesAfterLift) {
  MissionHarness h = make_harness();
  script_all_success(h);
  h.script("lift", "FAILURE lift_failed the target came off the dock");
  const exec::RunResult r = h.run_file(kAggregate);
  EXPECT_EQ(r.status, Status::kFailure);
  EXPECT_EQ(r.reason.code, "lift_failed");
  EXPECT_EQ(h.stats("aggregate").starts, 0);
  MissionHarness ok = make_harness();
  script_all_success(ok);
  EXPECT_EQ(ok.run_file(kAggregate).status, Status::kSuccess);
  EXPECT_EQ(ok.stats("aggregate").starts, 1);
}

TEST(SkillNodes, EveryTypeDeclaresItsParameters) {
  exec::Registry r;
  skills::register_skill_nodes(r, skills::unbound_skill_context());
  const std::vector<std::string> expected = {
      "aggregate",  "center",        "dock",      "execute",
      "lift",       "locate",        "plan_dock", "record_calibration_views",
      "search",     "select_target", "stow",      "target_in_view",
      "view_target"};
  EXPECT_EQ(r.names(), expected);
  const exec::NodeType* center = r.find("center");
  ASSERT_NE(center, nullptr);
  for (const char* p : {"v_min_rad_s", "v_max_rad_s", "v_f_rad_s", "delta_px", "ramp_rate_rad_s2",
                        "timeout_s", "mode"})
    EXPECT_NE(center->param(p), nullptr) << p;
  EXPECT_NE(r.find("plan_dock")->param("solver"), nullptr);
}

TEST(SkillNodes, BadSolverNameIsALoadError) {
  exec::Registry r;
  exec::register_builtin_nodes(r);
  skills::register_skill_nodes(r, skills::unbound_skill_context());
  const auto loaded = exec::load_mission_text(R"(mission: m
tree:
  sequence:
    - locate: {out: target}
    - plan_dock: {target: "{target}", out: path, solver: pso_fast}
)",
                                              "m.yaml", r);
  ASSERT_FALSE(loaded.ok());
  EXPECT_NE(loaded.report().find("m.yaml:5:"), std::string::npos) << loaded.report();
  EXPECT_NE(loaded.report().find("unknown IK solver 'pso_fast'"), std::string::npos)
      << loaded.report();
}

}  // namespace
}  // namespace dock6d
