// Semantics of the control nodes, including halting, asserted on traces.
#include <gtest/gtest.h>

#include "tests/executive/exec_test_nodes.hpp"

namespace dock6d::exec::test {
namespace {

TEST(Sequence, ResumesAtTheRunningChildAndSucceeds) {
  auto h = make_harness();
  h->script_path("act", "/sequence/act[0]", "RUNNING x2, SUCCESS");
  h->script_path("act", "/sequence/act[1]", "SUCCESS");
  const RunResult r = h->run_text(mission_text("  sequence: [act: {}, act: {}]\n"));
  EXPECT_EQ(r.status, Status::kSuccess);
  EXPECT_EQ(r.ticks, 3);
  EXPECT_EQ(h->trace().lines(),
            (Lines{"/sequence/act[0] RUNNING", "/sequence RUNNING", "/sequence/act[0] SUCCESS",
                   "/sequence/act[1] SUCCESS", "/sequence SUCCESS"}));
  EXPECT_EQ(h->stats("/sequence/act[1]").ticks, 1);  // memory: not re-ticked
}

TEST(Sequence, FailsWithTheChildsReasonAndSkipsTheRest) {
  auto h = make_harness();
  h->script_path("act", "/sequence/act[0]", "FAILURE target_lost tag 3 gone");
  const RunResult r = h->run_text(mission_text("  sequence: [act: {}, act: {}]\n"));
  EXPECT_EQ(r.status, Status::kFailure);
  EXPECT_EQ(r.reason.code, "target_lost");
  EXPECT_EQ(r.reason.message, "tag 3 gone");
  EXPECT_EQ(r.reason.node, "/sequence/act[0]");
  EXPECT_EQ(h->stats("/sequence/act[1]").ticks, 0);
  EXPECT_EQ(*h->tree().blackboard().get_if<std::string>("failure_code"), "target_lost");
  EXPECT_EQ(*h->tree().blackboard().get_if<std::string>("failure_node"), "/sequence/act[0]");
}

TEST(ReactiveSequence, AFailingConditionHaltsTheRunningActionOnce) {
  auto h = make_harness();
  h->script("cond", "SUCCESS x3, FAILURE target_lost");
  h->script("act", "RUNNING");
  const RunResult r = h->run_text(mission_text("  reactive_sequence: [cond: {}, act: {}]\n"));
  EXPECT_EQ(r.status, Status::kFailure);
  EXPECT_EQ(r.reason.code, "target_lost");
  EXPECT_EQ(r.ticks, 4);
  EXPECT_EQ(h->stats("cond").ticks, 4);  // re-checked every tick
  EXPECT_EQ(h->stats("act").ticks, 3);
  EXPECT_EQ(h->stats("act").starts, 1);
  EXPECT_EQ(h->stats("act").halts, 1);
  EXPECT_EQ(h->trace().lines_for("act"),
            (Lines{"/reactive_sequence/act[1] RUNNING", "/reactive_sequence/act[1] HALTED"}));
}

TEST(Fallback, TriesInOrderUntilOneSucceeds) {
  auto h = make_harness();
  h->script_path("act", "/fallback/act[0]", "FAILURE a");
  h->script_path("act", "/fallback/act[1]", "RUNNING, SUCCESS");
  h->script_path("act", "/fallback/act[2]", "SUCCESS");
  const RunResult r = h->run_text(mission_text("  fallback: [act: {}, act: {}, act: {}]\n"));
  EXPECT_EQ(r.status, Status::kSuccess);
  EXPECT_EQ(h->stats("/fallback/act[0]").ticks, 1);  // memory: not re-tried while [1] runs
  EXPECT_EQ(h->stats("/fallback/act[2]").ticks, 0);
}

TEST(Fallback, AllFailingGivesTheLastReason) {
  auto h = make_harness();
  h->script_path("act", "/fallback/act[0]", "FAILURE first");
  h->script_path("act", "/fallback/act[1]", "FAILURE second");
  const RunResult r = h->run_text(mission_text("  fallback: [act: {}, act: {}]\n"));
  EXPECT_EQ(r.status, Status::kFailure);
  EXPECT_EQ(r.reason.code, "second");
}

TEST(ReactiveFallback, AnEarlierSuccessHaltsTheRunningChild) {
  auto h = make_harness();
  h->script("cond", "FAILURE x2, SUCCESS");
  h->script("act", "RUNNING");
  const RunResult r = h->run_text(mission_text("  reactive_fallback: [cond: {}, act: {}]\n"));
  EXPECT_EQ(r.status, Status::kSuccess);
  EXPECT_EQ(r.ticks, 3);
  EXPECT_EQ(h->stats("act").halts, 1);
  EXPECT_EQ(h->stats("act").ticks, 2);
}

TEST(Parallel, SuccessThresholdHaltsTheRest) {
  auto h = make_harness();
  h->script_path("act", "/parallel/act[0]", "RUNNING x2, SUCCESS");
  h->script_path("act", "/parallel/act[1]", "RUNNING");
  const RunResult r = h->run_text(
      mission_text("  parallel: {success_threshold: 1, children: [act: {}, act: {}]}\n"));
  EXPECT_EQ(r.status, Status::kSuccess);
  EXPECT_EQ(r.ticks, 3);
  EXPECT_EQ(h->stats("/parallel/act[1]").halts, 1);
  EXPECT_EQ(h->stats("/parallel/act[0]").halts, 0);
}

TEST(Parallel, FinishedChildrenAreNotTickedAgain) {
  auto h = make_harness();
  h->script_path("act", "/parallel/act[0]", "SUCCESS");
  h->script_path("act", "/parallel/act[1]", "RUNNING x3, SUCCESS");
  const RunResult r = h->run_text(mission_text("  parallel: [act: {}, act: {}]\n"));
  EXPECT_EQ(r.status, Status::kSuccess);
  EXPECT_EQ(r.ticks, 4);
  EXPECT_EQ(h->stats("/parallel/act[0]").ticks, 1);
}

TEST(Parallel, FailureThresholdFailsWithTheFailingChildsReason) {
  auto h = make_harness();
  h->script_path("act", "/parallel/act[0]", "RUNNING");
  h->script_path("act", "/parallel/act[1]", "RUNNING, FAILURE dock_miss");
  h->script_path("act", "/parallel/act[2]", "RUNNING");
  const RunResult r = h->run_text(mission_text("  parallel: [act: {}, act: {}, act: {}]\n"));
  EXPECT_EQ(r.status, Status::kFailure);
  EXPECT_EQ(r.reason.code, "dock_miss");
  EXPECT_EQ(h->stats("/parallel/act[0]").halts, 1);
  EXPECT_EQ(h->stats("/parallel/act[2]").halts, 1);
}

TEST(Parallel, FailsAsSoonAsSuccessIsImpossible) {
  auto h = make_harness();
  h->script_path("act", "/parallel/act[0]", "FAILURE a");
  h->script_path("act", "/parallel/act[1]", "RUNNING");
  const RunResult r = h->run_text(
      mission_text("  parallel: {failure_threshold: -1, children: [act: {}, act: {}]}\n"));
  EXPECT_EQ(r.status, Status::kFailure);
  EXPECT_EQ(r.ticks, 1);
  // Decided by act[0]: act[1] is not started only to be halted at once.
  EXPECT_EQ(h->stats("/parallel/act[1]").ticks, 0);
  EXPECT_EQ(h->stats("/parallel/act[1]").halts, 0);
}

const char* kMachine = R"(  state_machine:
    initial: search
    states:
      search:
        tree: {act: {name: look}}
        on: {success: dock, target_lost: search}
      dock:
        tree: {act: {name: latch}}
        on: {success: SUCCESS, dock_miss: search, failure: FAILURE}
)";

TEST(StateMachine, FollowsTransitionsOnSuccessAndFailureCodes) {
  auto h = make_harness();
  h->script_path("act", "/state_machine/look[search]", "FAILURE target_lost, RUNNING, SUCCESS");
  h->script_path("act", "/state_machine/latch[dock]", "FAILURE dock_miss, SUCCESS");
  const RunResult r = h->run_text(mission_text(kMachine));
  EXPECT_EQ(r.status, Status::kSuccess);
  // search fails (target_lost -> search, from the next tick), runs, succeeds ->
  // dock misses -> search (continues its script: SUCCESS) -> dock succeeds.
  EXPECT_EQ(
      h->trace().lines(),
      (Lines{"/state_machine/look[search] FAILURE target_lost", "/state_machine RUNNING",
             "/state_machine/look[search] RUNNING", "/state_machine/look[search] SUCCESS",
             "/state_machine/latch[dock] FAILURE dock_miss", "/state_machine/look[search] SUCCESS",
             "/state_machine/latch[dock] SUCCESS", "/state_machine SUCCESS"}));
}

TEST(StateMachine, AnOutcomeWithoutTransitionEndsWithIt) {
  auto h = make_harness();
  h->script_path("act", "/state_machine/look[search]", "FAILURE stuck");
  const RunResult r = h->run_text(mission_text(kMachine));
  EXPECT_EQ(r.status, Status::kFailure);
  EXPECT_EQ(r.reason.code, "stuck");
}

TEST(StateMachine, BoundsTheNumberOfTransitions) {
  auto h = make_harness();
  h->script("act", "FAILURE target_lost");
  const RunResult r = h->run_text(mission_text(R"(  state_machine:
    initial: search
    max_transitions: 5
    states:
      search: {tree: {act: {}}, on: {target_lost: search}}
)"));
  EXPECT_EQ(r.status, Status::kFailure);
  EXPECT_EQ(r.reason.code, "state_machine_limit");
  EXPECT_EQ(h->stats("act").ticks, 6);
}

TEST(StateMachine, HaltingHaltsTheCurrentState) {
  auto h = make_harness();
  h->script("act", "RUNNING");
  const RunResult r = h->run_text(mission_text(R"(  timeout:
    timeout_s: 0.3
    child:
      state_machine:
        initial: a
        states:
          a: {tree: {act: {}}}
)"));
  EXPECT_EQ(r.reason.code, "timeout");
  EXPECT_EQ(h->stats("act").halts, 1);
}

}  // namespace
}  // namespace dock6d::exec::test
