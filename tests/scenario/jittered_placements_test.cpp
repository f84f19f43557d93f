// Missions on jittered Table I placements (missions/scenarios/
// table1_jitter.yaml: the target moved up to 12 mm and turned up to 6 deg,
// the rig started up to 2.5 deg off) that failed: dock_and_aggregate.yaml
// in aggregate's reach, dock.yaml in the first locate. One run each through
// the real ODE world, as a user runs it, judged by the ground-truth
// evaluator. Each seed is one that failed before its fix; the comment says
// how.
#include <gtest/gtest.h>

#include <filesystem>

#include "app/results.hpp"
#include "tests/support/dock6d_cli.hpp"

namespace dock6d {
namespace {

namespace fs = std::filesystem;
const std::string kSrc = DOCK6D_SOURCE_DIR;

tools::RunSummary run_jittered(const std::string& mission, const std::string& scenario,
                               std::uint64_t seed, const std::string& noise, const fs::path& out,
                               int* rc) {
  *rc = testing::run_dock6d("run " + kSrc + "/missions/" + mission + " --scenario '" + kSrc +
                            "/missions/scenarios/table1_jitter.yaml#" + scenario + "' --seed " +
                            std::to_string(seed) + " --noise " + noise + " --out " + out.string());
  return tools::read_summary_json((out / "summary.json").string());
}

struct Case {
  const char* scenario;
  std::uint64_t seed;
  const char* noise;
};

class JitteredAggregate : public ::testing::TestWithParam<Case> {};

TEST_P(JitteredAggregate, DocksLiftsAggregatesAndReaches) {
  const Case c = GetParam();
  std::string name = std::string(c.scenario) + "_" + std::to_string(c.seed) + "_" + c.noise;
  for (char& ch : name)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  const fs::path out = testing::scratch_path("scenario", "aggregate_" + name);
  int rc = -1;
  const tools::RunSummary s =
      run_jittered("dock_and_aggregate.yaml", c.scenario, c.seed, c.noise, out, &rc);
  EXPECT_EQ(rc, 0) << s.failure_reason << ": " << s.failure_message;
  EXPECT_EQ(s.status, "success") << s.failure_reason << ": " << s.failure_message;
  EXPECT_TRUE(s.docked);
  EXPECT_TRUE(s.lifted);
  // The mission's last nodes ran: aggregate's reach arrived, then the wait.
  const std::string trace = testing::read_text(out / "trace.jsonl");
  EXPECT_NE(trace.find("\"/sequence/aggregate[2]\",\"status\":\"SUCCESS\""), std::string::npos)
      << "aggregate did not succeed";
}

INSTANTIATE_TEST_SUITE_P(
    Seeds, JitteredAggregate,
    ::testing::Values(
        // Failed on main (2087f89) in the batch of docs/results.md, issue
        // 20; each case the profile it failed under.
        // The reach's joint 5 (the pitch next to the latched docks) turned
        // to 30 deg, where the carried module's dock plate meets the arm's
        // end module, and joint 6 with it: arm_stalled, 0.74 rad off (the
        // first planner with the aggregated chain; main docked it).
        Case{"C-3 left", 20601, "ideal"},
        // Joint 5 started the reach at 24 deg and the move turned it
        // further, into the same contact: arm_stalled, 0.11 rad off.
        Case{"C-2 right", 20302, "hardware_like"},
        // The unplanned reach loaded the first pitch joint past its torque
        // limit (C-3 front, arm_stalled 0.11-0.16 rad off), or rose to the
        // bar, or turned a roll through its +-pi wrap (6.28 rad off).
        Case{"C-3 front", 20501, "hardware_like"}, Case{"C-3 front", 20502, "hardware_like"},
        Case{"C-3 front", 20503, "hardware_like"}, Case{"C-3 left", 20602, "hardware_like"},
        Case{"C-3 left", 20603, "hardware_like"}, Case{"C-3 back", 20402, "ideal"},
        Case{"C-3 back", 20403, "hardware_like"},
        // The tag cut off at the bottom of the image after centring:
        // target_lost in the first locate, every attempt (C-4 drew C-1 near).
        Case{"C-1 near", 20003, "hardware_like"}, Case{"C-4", 20803, "ideal"}),
    [](const auto& info) {
      std::string n = std::string(info.param.scenario) + "_" + std::to_string(info.param.seed) +
                      "_" + info.param.noise;
      for (char& ch : n)
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      return n;
    });

// C-1 near, hardware_like, seed 20001: after centring, the marker was in
// view and the tag's lower edge out of the image; all four attempts failed
// target_lost in the first locate ("0 of 6 tag sightings in 8 s"). The
// camera's step back brings the whole tag in.
TEST(JitteredDock, NearStartWithTheTagCutOffDocks) {
  const fs::path out = testing::scratch_path("scenario", "dock_C_1_near_20001");
  int rc = -1;
  const tools::RunSummary s =
      run_jittered("dock.yaml", "C-1 near", 20001, "hardware_like", out, &rc);
  EXPECT_EQ(rc, 0) << s.failure_reason << ": " << s.failure_message;
  EXPECT_EQ(s.status, "success") << s.failure_reason << ": " << s.failure_message;
  EXPECT_TRUE(s.docked);
  EXPECT_TRUE(s.lifted);
}

}  // namespace
}  // namespace dock6d
