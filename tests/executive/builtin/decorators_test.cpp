// Semantics of the decorators (retry, repeat, timeout, inverter,
// force_success, force_failure, recover) and subtree, including halting.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/executive/exec_test_nodes.hpp"

namespace dock6d::exec::test {
namespace {

TEST(Retry, ReRunsAfterFailureUntilSuccess) {
  auto h = make_harness();
  h->script("act", "FAILURE a, RUNNING, FAILURE b, SUCCESS");
  const RunResult r = h->run_text(mission_text("  retry: {attempts: 3, child: {act: {}}}\n"));
  EXPECT_EQ(r.status, Status::kSuccess);
  EXPECT_EQ(h->stats("act").starts, 3);
  EXPECT_EQ(r.ticks, 4);  // a failure is retried from the next tick
}

TEST(Retry, FailsWithTheLastReasonWhenAttemptsRunOut) {
  auto h = make_harness();
  h->script("act", "FAILURE a, FAILURE b, SUCCESS");
  const RunResult r = h->run_text(mission_text("  retry: {attempts: 2, child: {act: {}}}\n"));
  EXPECT_EQ(r.status, Status::kFailure);
  EXPECT_EQ(r.reason.code, "b");
  EXPECT_EQ(h->stats("act").ticks, 2);
}

TEST(Repeat, RunsTheChildTimesAndStopsAtAFailure) {
  auto h = make_harness();
  h->script("act", "RUNNING, SUCCESS");
  EXPECT_EQ(h->run_text(mission_text("  repeat: {times: 3, child: {act: {}}}\n")).status,
            Status::kSuccess);
  EXPECT_EQ(h->stats("act").starts, 3);
  h->script("act", "SUCCESS, FAILURE broke");
  const RunResult r = h->run_text(mission_text("  repeat: {times: 3, child: {act: {}}}\n"));
  EXPECT_EQ(r.reason.code, "broke");
  EXPECT_EQ(h->stats("act").ticks, 2);
}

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

TEST(Timeout, PassesAChildThatFinishesInTime) {
  auto h = make_harness();
  h->script("act", "RUNNING x3, SUCCESS");
  EXPECT_EQ(h->run_text(mission_text("  timeout: {timeout_s: 0.5, child: {act: {}}}\n")).status,
            Status::kSuccess);
}

TEST(Timeout, ReadsItsLimitFromTheBlackboard) {
  auto h = make_harness();
  h->script("act", "RUNNING");
  const RunResult r = h->run_text(
      "mission: t\ntick_period_s: 0.1\nblackboard: {limit: 0.2}\n"
      "tree: {timeout: {timeout_s: \"{limit}\", child: {act: {}}}}\n");
  EXPECT_DOUBLE_EQ(r.sim_time_s, 0.2);
}

TEST(Inverter, SwapsSuccessAndFailure) {
  auto h = make_harness();
  h->script("act", "RUNNING, SUCCESS");
  RunResult r = h->run_text(mission_text("  inverter: {child: {act: {}}}\n"));
  EXPECT_EQ(r.status, Status::kFailure);
  EXPECT_EQ(r.reason.code, "inverted");
  h->script("act", "FAILURE x");
  EXPECT_EQ(h->run_text(mission_text("  inverter: {child: {act: {}}}\n")).status, Status::kSuccess);
}

TEST(ForceSuccessAndFailure, OverrideTheOutcome) {
  auto h = make_harness();
  h->script("act", "FAILURE x");
  EXPECT_EQ(h->run_text(mission_text("  force_success: {child: {act: {}}}\n")).status,
            Status::kSuccess);
  h->script("act", "SUCCESS");
  const RunResult r = h->run_text(mission_text("  force_failure: {child: {act: {}}}\n"));
  EXPECT_EQ(r.reason.code, "forced_failure");
  h->script("act", "FAILURE own");
  EXPECT_EQ(h->run_text(mission_text("  force_failure: {child: {act: {}}}\n")).reason.code, "own");
}

const char* kRecover = R"(  recover:
    attempts: 2
    child: {act: {name: dock}}
    on:
      target_lost: {act: {name: research}}
      failure: {act: {name: back_off}}
)";

TEST(Recover, RunsTheMatchingRecoveryThenTheChildAgain) {
  auto h = make_harness();
  h->script_path("act", "/recover/dock", "FAILURE target_lost, RUNNING, SUCCESS");
  h->script_path("act", "/recover/research[target_lost]", "RUNNING, SUCCESS");
  const RunResult r = h->run_text(mission_text(kRecover));
  EXPECT_EQ(r.status, Status::kSuccess);
  EXPECT_EQ(
      h->trace().lines(),
      (Lines{"/recover/dock FAILURE target_lost", "/recover RUNNING",
             "/recover/research[target_lost] RUNNING", "/recover/research[target_lost] SUCCESS",
             "/recover/dock RUNNING", "/recover/dock SUCCESS", "/recover SUCCESS"}));
  EXPECT_EQ(h->stats("/recover/back_off[failure]").ticks, 0);
}

TEST(Recover, UsesTheCatchAllForOtherCodes) {
  auto h = make_harness();
  h->script_path("act", "/recover/dock", "FAILURE dock_miss, SUCCESS");
  EXPECT_EQ(h->run_text(mission_text(kRecover)).status, Status::kSuccess);
  EXPECT_EQ(h->stats("/recover/back_off[failure]").ticks, 1);
}

TEST(Recover, FailsWithTheLastReasonWhenAttemptsRunOut) {
  auto h = make_harness();
  h->script_path("act", "/recover/dock",
                 "FAILURE target_lost, FAILURE dock_miss, FAILURE last_one");
  const RunResult r = h->run_text(mission_text(kRecover));
  EXPECT_EQ(r.status, Status::kFailure);
  EXPECT_EQ(r.reason.code, "last_one");
  EXPECT_EQ(h->stats("/recover/dock").ticks, 3);
}

TEST(Recover, AFailingRecoveryFailsWithItsReason) {
  auto h = make_harness();
  h->script_path("act", "/recover/dock", "FAILURE target_lost");
  h->script_path("act", "/recover/research[target_lost]", "FAILURE search_exhausted");
  EXPECT_EQ(h->run_text(mission_text(kRecover)).reason.code, "search_exhausted");
}

TEST(Recover, WithoutARecoveryForTheCodeFailsAtOnce) {
  auto h = make_harness();
  h->script("act", "FAILURE dock_miss");
  const RunResult r = h->run_text(mission_text(R"(  recover:
    child: {act: {}}
    on: {target_lost: {act: {}}}
)"));
  EXPECT_EQ(r.reason.code, "dock_miss");
  EXPECT_EQ(h->stats("act").ticks, 1);
}

TEST(Recover, HaltingHaltsTheRunningRecovery) {
  auto h = make_harness();
  h->script_path("act", "/timeout/recover/dock", "FAILURE target_lost");
  h->script_path("act", "/timeout/recover/research[target_lost]", "RUNNING");
  const RunResult r = h->run_text(mission_text(R"(  timeout:
    timeout_s: 0.3
    child:
      recover:
        child: {act: {name: dock}}
        on: {target_lost: {act: {name: research}}}
)"));
  EXPECT_EQ(r.reason.code, "timeout");
  EXPECT_EQ(h->stats("/timeout/recover/research[target_lost]").halts, 1);
  EXPECT_EQ(h->stats("/timeout/recover/dock").halts, 0);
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
