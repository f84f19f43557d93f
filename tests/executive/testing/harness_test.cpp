// The mission test harness itself: script parsing, stand-ins keeping the
// replaced type's declaration, per-path scripts, visited-node traces.
#include <gtest/gtest.h>

#include "tests/executive/exec_test_nodes.hpp"

namespace dock6d::exec::test {
namespace {

using testing::parse_script;

TEST(Script, ParsesStatusesRepeatsCodesAndMessages) {
  const auto steps = parse_script("RUNNING x3, FAILURE target_lost tag left the view, SUCCESS");
  ASSERT_EQ(steps.size(), 3u);
  EXPECT_EQ(steps[0].status, Status::kRunning);
  EXPECT_EQ(steps[0].repeat, 3);
  EXPECT_EQ(steps[1].code, "target_lost");
  EXPECT_EQ(steps[1].message, "tag left the view");
  EXPECT_EQ(steps[2].status, Status::kSuccess);
  EXPECT_EQ(parse_script("FAILURE")[0].code, "scripted_failure");
  EXPECT_THROW(parse_script("DONE"), std::invalid_argument);
  EXPECT_THROW(parse_script("SUCCESS oops"), std::invalid_argument);
  EXPECT_THROW(parse_script(""), std::invalid_argument);
}

TEST(Harness, RunningForThreeTicksThenFailure) {
  testing::MissionHarness h(register_test_nodes);
  h.script("act", "RUNNING x3, FAILURE target_lost");
  const RunResult r =
      h.run_text("mission: m\ntree: {retry: {attempts: 2, child: {act: {name: search}}}}\n");
  EXPECT_EQ(r.status, Status::kFailure);
  EXPECT_EQ(r.reason.code, "target_lost");
  // First attempt: RUNNING x3 then FAILURE; the script's last step repeats,
  // so the second attempt fails at once.
  EXPECT_EQ(h.trace().lines(),
            (Lines{"/retry/search RUNNING", "/retry RUNNING", "/retry/search FAILURE target_lost",
                   "/retry/search FAILURE target_lost", "/retry FAILURE target_lost"}));
  EXPECT_EQ(h.stats("act").ticks, 5);
  EXPECT_EQ(h.stats("act").starts, 2);
}

TEST(Harness, StandInsKeepTheDeclaredParameters) {
  testing::MissionHarness h(register_test_nodes);
  h.script("wait", "SUCCESS");
  EXPECT_THROW(h.run_text("mission: m\ntree: {wait: {duration: 1}}\n"), std::runtime_error);
  EXPECT_EQ(h.run_text("mission: m\ntree: {wait: {duration_s: 100}}\n").ticks, 1);
  EXPECT_THROW(h.script("nonexistent", "SUCCESS"), std::invalid_argument);
}

TEST(Harness, ScriptsByPathOverrideScriptsByType) {
  testing::MissionHarness h(register_test_nodes);
  h.script("act", "SUCCESS");
  h.script_path("act", "/fallback/act[0]", "FAILURE nope");
  const RunResult r = h.run_text("mission: m\ntree: {fallback: [act: {}, act: {}]}\n");
  EXPECT_EQ(r.status, Status::kSuccess);
  EXPECT_EQ(h.trace().lines_for("act"),
            (Lines{"/fallback/act[0] FAILURE nope", "/fallback/act[1] SUCCESS"}));
}

TEST(Harness, RunsMissionFilesFromTheRepository) {
  testing::MissionHarness h;
  h.script("wait", "SUCCESS");
  const RunResult r = h.run_file(std::string(DOCK6D_SOURCE_DIR) + "/missions/demo_executive.yaml");
  EXPECT_EQ(r.status, Status::kSuccess);
  EXPECT_EQ(h.trace().lines_for("increment").size(), 3u);  // found on the third look
}

}  // namespace
}  // namespace dock6d::exec::test
