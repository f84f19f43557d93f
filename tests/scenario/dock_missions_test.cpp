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

// How often the recovery for `code` ran (its log node succeeded).
long recoveries(const MissionHarness& h, const std::string& code) {
  long n = 0;
  for (const auto& l : h.trace().lines_for("log[" + code + "]"))
    if (l.ends_with(" SUCCESS")) ++n;
  return n;
}

// One way a mission goes when its skills fail as scripted: the outcome and
// what ran how often. The recovery is by cause (missions/dock.yaml's
// recover): each code has its own recovery, which logs why, and the attempt
// runs again from the top.
struct Scripted {
  std::string type;
  std::string script;
  std::string path = "";  // only the node at this path ("": every node of the type)
};
enum class Count { kStarts, kHalts, kRecoveries };  // of a node type or path; of a code
struct Counted {
  Count count;
  std::string of;
  long n;
};
struct MissionCase {
  std::string name;
  std::vector<std::string> missions;  // each ends so
  std::vector<Scripted> scripts;      // on top of every skill succeeding
  Status status;
  std::string code;  // the failure's code
  std::vector<Counted> counts;
};

const char* kTransitDrift = "SUCCESS x2, FAILURE check_failed, SUCCESS";
const char* kIkPlan = "/sequence/recover[0]/sequence/plan_dock[4]";

const std::vector<MissionCase> kMissionCases = {
    // The rig drifts on the 2nd tick of the first execution: target_in_view
    // fails, execute is halted, the attempt fails as target lost
    // (check_failed) and the retry searches again.
    {"DriftDuringExecuteHaltsItAndSearchesAgain",
     {kDock},
     {{"target_in_view", kTransitDrift}, {"execute", "RUNNING x5, SUCCESS"}},
     Status::kSuccess,
     "",
     {{Count::kHalts, "execute", 1},
      {Count::kStarts, "search", 2},
      {Count::kStarts, "dock", 1},
      {Count::kRecoveries, "check_failed", 1}}},
    {"DockMissIsRetriedThenFailsWithItsCode",
     {kDock},
     {{"dock", "FAILURE dock_miss outside the capture envelope"}},
     Status::kFailure,
     "dock_miss",
     {{Count::kStarts, "dock", 4},  // retry attempts: 4
      {Count::kStarts, "lift", 0}}},
    {"TargetLostRecoversWithItsOwnRecoveryAndSearchesAgain",
     {kDock},
     {{"center", "FAILURE target_lost the marker left the view, SUCCESS"}},
     Status::kSuccess,
     "",
     {{Count::kRecoveries, "target_lost", 1},
      {Count::kRecoveries, "failure", 0},
      {Count::kStarts, "search", 2},
      {Count::kStarts, "stow", 2}}},  // backs out before the new search
    {"IkUnreachableRecentresAndReplans",
     {kDock},
     {{"plan_dock", "FAILURE ik_unreachable no solution, SUCCESS", kIkPlan}},
     Status::kSuccess,
     "",
     {{Count::kRecoveries, "ik_unreachable", 1},
      {Count::kStarts, "center", 2},
      {Count::kStarts, kIkPlan, 2}}},
    {"AModuleDeadStopsAtOnceWithoutAnotherAttempt",
     {kDock},
     {{"execute", "RUNNING x2, FAILURE module_dead joint 3 silent"}},
     Status::kFailure,
     "module_dead",
     {{Count::kStarts, "execute", 1}, {Count::kStarts, "search", 1}, {Count::kStarts, "dock", 0}}},
    {"ADeadLatchModuleStopsEitherMission",
     {kDock, kAggregate},
     {{"dock", "FAILURE module_dead the latch module is silent"}},
     Status::kFailure,
     "module_dead",
     {{Count::kStarts, "dock", 1}}},
    {"AggregateComesAfterLift",
     {kAggregate},
     {{"lift", "FAILURE lift_failed the target came off the dock"}},
     Status::kFailure,
     "lift_failed",
     {{Count::kStarts, "aggregate", 0}}},
    {"AggregateRunsOnceLiftSucceeds",
     {kAggregate},
     {},
     Status::kSuccess,
     "",
     {{Count::kStarts, "aggregate", 1}}},
};

// What ran how often, as the case counts it.
void expect_counts(const MissionHarness& h, const std::vector<Counted>& counts) {
  for (const Counted& k : counts) {
    const long n = k.count == Count::kRecoveries ? recoveries(h, k.of)
                   : k.count == Count::kHalts    ? h.stats(k.of).halts
                                                 : h.stats(k.of).starts;
    EXPECT_EQ(n, k.n) << (k.count == Count::kRecoveries ? "recoveries of "
                          : k.count == Count::kHalts    ? "halts of "
                                                        : "starts of ")
                      << k.of;
  }
}

class DockMission : public ::testing::TestWithParam<MissionCase> {};

TEST_P(DockMission, EndsAsScripted) {
  const MissionCase& c = GetParam();
  for (const std::string& mission : c.missions) {
    SCOPED_TRACE(mission);
    MissionHarness h = make_harness();
    script_all_success(h);
    for (const Scripted& s : c.scripts)
      s.path.empty() ? h.script(s.type, s.script) : h.script_path(s.type, s.path, s.script);
    const exec::RunResult r = h.run_file(mission);
    EXPECT_EQ(r.status, c.status);
    if (c.status == Status::kFailure) {
      EXPECT_EQ(r.reason.code, c.code);
    }
    expect_counts(h, c.counts);
  }
}

INSTANTIATE_TEST_SUITE_P(DockMissions, DockMission, ::testing::ValuesIn(kMissionCases),
                         [](const ::testing::TestParamInfo<MissionCase>& i) {
                           return i.param.name;
                         });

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
