// Semantics of the decorators (retry, repeat, timeout, inverter,
// force_success, force_failure, recover) and subtree, including halting.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/executive/run_case.hpp"

namespace dock6d::exec::test {
namespace {

const char* kRecover = R"(  recover:
    attempts: 2
    child: {act: {name: dock}}
    on:
      target_lost: {act: {name: research}}
      failure: {act: {name: back_off}}
)";

const RunCase kCases[] = {
    // a failure is retried from the next tick
    RunCase("RetryReRunsAfterFailureUntilSuccess", "  retry: {attempts: 3, child: {act: {}}}\n",
            {{"act", "", "FAILURE a, RUNNING, FAILURE b, SUCCESS"}}, "SUCCESS", 4,
            {{"act", kStarts, 3}}),
    RunCase("RetryFailsWithTheLastReasonWhenAttemptsRunOut",
            "  retry: {attempts: 2, child: {act: {}}}\n",
            {{"act", "", "FAILURE a, FAILURE b, SUCCESS"}}, "FAILURE b", 0, {{"act", kTicks, 2}}),
    RunCase("RepeatRunsTheChildTimes", "  repeat: {times: 3, child: {act: {}}}\n",
            {{"act", "", "RUNNING, SUCCESS"}}, "SUCCESS", 0, {{"act", kStarts, 3}}),
    RunCase("RepeatStopsAtAFailure", "  repeat: {times: 3, child: {act: {}}}\n",
            {{"act", "", "SUCCESS, FAILURE broke"}}, "FAILURE broke", 0, {{"act", kTicks, 2}}),
    RunCase("TimeoutPassesAChildThatFinishesInTime",
            "  timeout: {timeout_s: 0.5, child: {act: {}}}\n", {{"act", "", "RUNNING x3, SUCCESS"}},
            "SUCCESS"),
    RunCase("InverterTurnsSuccessIntoFailure", "  inverter: {child: {act: {}}}\n",
            {{"act", "", "RUNNING, SUCCESS"}}, "FAILURE inverted"),
    RunCase("InverterTurnsFailureIntoSuccess", "  inverter: {child: {act: {}}}\n",
            {{"act", "", "FAILURE x"}}, "SUCCESS"),
    RunCase("ForceSuccessOverridesAFailure", "  force_success: {child: {act: {}}}\n",
            {{"act", "", "FAILURE x"}}, "SUCCESS"),
    RunCase("ForceFailureOverridesASuccess", "  force_failure: {child: {act: {}}}\n",
            {{"act", "", "SUCCESS"}}, "FAILURE forced_failure"),
    RunCase("ForceFailureKeepsTheChildsOwnReason", "  force_failure: {child: {act: {}}}\n",
            {{"act", "", "FAILURE own"}}, "FAILURE own"),
    RunCase("RecoverRunsTheMatchingRecoveryThenTheChildAgain", kRecover,
            {{"act", "/recover/dock", "FAILURE target_lost, RUNNING, SUCCESS"},
             {"act", "/recover/research[target_lost]", "RUNNING, SUCCESS"}},
            "SUCCESS", 0, {{"/recover/back_off[failure]", kTicks, 0}},
            {"/recover/dock FAILURE target_lost", "/recover RUNNING",
             "/recover/research[target_lost] RUNNING", "/recover/research[target_lost] SUCCESS",
             "/recover/dock RUNNING", "/recover/dock SUCCESS", "/recover SUCCESS"}),
    RunCase("RecoverUsesTheCatchAllForOtherCodes", kRecover,
            {{"act", "/recover/dock", "FAILURE dock_miss, SUCCESS"}}, "SUCCESS", 0,
            {{"/recover/back_off[failure]", kTicks, 1}}),
    RunCase("RecoverFailsWithTheLastReasonWhenAttemptsRunOut", kRecover,
            {{"act", "/recover/dock", "FAILURE target_lost, FAILURE dock_miss, FAILURE last_one"}},
            "FAILURE last_one", 0, {{"/recover/dock", kTicks, 3}}),
    RunCase("RecoverAFailingRecoveryFailsWithItsReason", kRecover,
            {{"act", "/recover/dock", "FAILURE target_lost"},
             {"act", "/recover/research[target_lost]", "FAILURE search_exhausted"}},
            "FAILURE search_exhausted"),
    RunCase("RecoverWithoutARecoveryForTheCodeFailsAtOnce", R"(  recover:
    child: {act: {}}
    on: {target_lost: {act: {}}}
)",
            {{"act", "", "FAILURE dock_miss"}}, "FAILURE dock_miss", 0, {{"act", kTicks, 1}}),
    RunCase("RecoverHaltingHaltsTheRunningRecovery", R"(  timeout:
    timeout_s: 0.3
    child:
      recover:
        child: {act: {name: dock}}
        on: {target_lost: {act: {name: research}}}
)",
            {{"act", "/timeout/recover/dock", "FAILURE target_lost"},
             {"act", "/timeout/recover/research[target_lost]", "RUNNING"}},
            "FAILURE timeout", 0,
            {{"/timeout/recover/research[target_lost]", kHalts, 1},
             {"/timeout/recover/dock", kHalts, 0}}),
};

CASE_TABLE(Decorators, Runs, expect_run, kCases);

TEST(Timeout, FailsWithTimeoutAndHaltsTheChildOnce) {
  auto h = make_harness();
  h->script("act", "RUNNING");
  const RunResult r = h->run_text(mission_text("  timeout: {timeout_s: 0.5, child: {act: {}}}\n"));
  EXPECT_EQ(r.status, Status::kFailure);
  EXPECT_EQ(r.reason.code, "timeout");
  EXPECT_EQ(r.reason.message, "act did not finish within 0.5 s");
  EXPECT_DOUBLE_EQ(r.sim_time_s, 0.5);
  EXPECT_EQ(h->stats("act").ticks, 5);  // t = 0, 0.1, ..., 0.4
  EXPECT_EQ(h->stats("act").halts, 1);
}

TEST(Timeout, ReadsItsLimitFromTheBlackboard) {
  auto h = make_harness();
  h->script("act", "RUNNING");
  const RunResult r = h->run_text(
      "mission: t\ntick_period_s: 0.1\nblackboard: {limit: 0.2}\n"
      "tree: {timeout: {timeout_s: \"{limit}\", child: {act: {}}}}\n");
  EXPECT_DOUBLE_EQ(r.sim_time_s, 0.2);
}

TEST(Nesting, ATickTicksEachNodeAtMostOnceHoweverDecoratorsNest) {
  // 40 nested retries of 1000 attempts around a failing leaf: if retries
  // re-ran children within the tick this would be 1000^40 leaf ticks.
  std::string text = "mission: t\nmax_time_s: 1\ntick_period_s: 0.5\ntree:\n";
  std::string indent = "  ";
  for (int i = 0; i < 40; ++i) {
    text += indent + "retry:\n" + indent + "  attempts: 1000\n" + indent + "  child:\n";
    indent += "    ";
  }
  text += indent + "act: {}\n";
  auto h = make_harness();
  h->script("act", "FAILURE x");
  const RunResult r = h->run_text(text);
  EXPECT_EQ(r.reason.code, "mission_timeout");
  EXPECT_EQ(r.ticks, 3);
  EXPECT_EQ(h->stats("act").ticks, 3);
}

class SubtreeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("dock6d_subtree_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return (dir_ / name).string();
  }
  std::filesystem::path dir_;
};

TEST_F(SubtreeTest, RemapsParametersAndScopesTheBlackboard) {
  write("inner.yaml", R"(mission: inner
blackboard: {own: 7, limit: 99}
tree:
  sequence:
    - check: {key: "{limit}", op: eq, value: 2}
    - set: {key: result, value: "{own}"}
    - set: {key: private, value: 1}
)");
  const std::string outer = write("outer.yaml", R"(mission: outer
blackboard: {max: 2}
tree:
  sequence:
    - subtree: {file: inner.yaml, remap: {limit: "{max}", result: "{answer}"}}
    - check: {key: "{answer}", op: eq, value: 7}
)");
  auto h = make_harness();
  const RunResult r = h->run_file(outer);
  EXPECT_EQ(r.status, Status::kSuccess) << r.reason.code << ": " << r.reason.message;
  Blackboard& bb = h->tree().blackboard();
  EXPECT_EQ(*bb.get_if<int>("answer"), 7);
  EXPECT_FALSE(bb.contains("private"));  // stays in the subtree's scope
  EXPECT_FALSE(bb.contains("own"));
  EXPECT_EQ(h->trace().lines().front(), "/sequence/subtree[0]/sequence/check[0] SUCCESS");
}

TEST_F(SubtreeTest, OuterNamesAreInvisibleWithoutARemap) {
  write("inner.yaml", "mission: inner\ntree: {check: {key: \"{max}\", op: eq, value: 2}}\n");
  const std::string outer = write(
      "outer.yaml", "mission: outer\nblackboard: {max: 2}\ntree: {subtree: {file: inner.yaml}}\n");
  auto h = make_harness();
  const LoadResult r = load_mission_file(outer, h->registry());
  ASSERT_FALSE(r.ok());
  ASSERT_EQ(r.diagnostics.size(), 1u);
  EXPECT_EQ(r.diagnostics[0].file, (dir_ / "inner.yaml").string());
  EXPECT_EQ(r.diagnostics[0].message,
            "unresolvable reference '{max}' for 'key' of 'check' (expected a name under "
            "blackboard:, a subtree remap, or an output of a node in this file)");
}

TEST_F(SubtreeTest, AFailureInsideIsRecordedInBothScopes) {
  write("inner.yaml", "mission: inner\ntree: {fail: {code: dock_miss, message: off by 4 mm}}\n");
  const std::string outer =
      write("outer.yaml", "mission: outer\ntree: {subtree: {file: inner.yaml}}\n");
  auto h = make_harness();
  const RunResult r = h->run_file(outer);
  EXPECT_EQ(r.reason.code, "dock_miss");
  EXPECT_EQ(r.reason.node, "/subtree/fail");
  EXPECT_EQ(*h->tree().blackboard().get_if<std::string>("failure_message"), "off by 4 mm");
}

TEST_F(SubtreeTest, IncludeCyclesAreReported) {
  write("a.yaml", "mission: a\ntree: {subtree: {file: b.yaml}}\n");
  write("b.yaml", "mission: b\ntree:\n  sequence:\n    - subtree: {file: a.yaml}\n");
  auto h = make_harness();
  const LoadResult r = load_mission_file((dir_ / "a.yaml").string(), h->registry());
  ASSERT_EQ(r.diagnostics.size(), 1u);
  const Diagnostic& d = r.diagnostics[0];
  EXPECT_EQ(d.file, (dir_ / "b.yaml").string());
  EXPECT_EQ(d.line, 4);
  EXPECT_EQ(d.column, 7);
  EXPECT_EQ(d.message, "subtree include cycle: " + (dir_ / "a.yaml").string() + " -> " +
                           (dir_ / "b.yaml").string() + " -> " + (dir_ / "a.yaml").string() +
                           " (expected files that do not include themselves)");
}

TEST_F(SubtreeTest, TheSameFileMayBeIncludedTwice) {
  write("leaf.yaml", "mission: leaf\ntree: {wait: {duration_s: 0.1}}\n");
  const std::string outer = write(
      "outer.yaml",
      "mission: o\ntree: {sequence: [subtree: {file: leaf.yaml}, subtree: {file: leaf.yaml}]}\n");
  auto h = make_harness();
  EXPECT_EQ(h->run_file(outer).status, Status::kSuccess);
}

}  // namespace
}  // namespace dock6d::exec::test
