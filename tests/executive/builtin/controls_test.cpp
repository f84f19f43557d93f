// Semantics of the control nodes, including halting, asserted on traces.
#include <gtest/gtest.h>

#include "tests/executive/run_case.hpp"

namespace dock6d::exec::test {
namespace {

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

const RunCase kCases[] = {
    // memory: not re-ticked
    RunCase("SequenceResumesAtTheRunningChildAndSucceeds", "  sequence: [act: {}, act: {}]\n",
            {{"act", "/sequence/act[0]", "RUNNING x2, SUCCESS"},
             {"act", "/sequence/act[1]", "SUCCESS"}},
            "SUCCESS", 3, {{"/sequence/act[1]", kTicks, 1}},
            {"/sequence/act[0] RUNNING", "/sequence RUNNING", "/sequence/act[0] SUCCESS",
             "/sequence/act[1] SUCCESS", "/sequence SUCCESS"}),
    // memory: [0] is not re-tried while [1] runs
    RunCase("FallbackTriesInOrderUntilOneSucceeds", "  fallback: [act: {}, act: {}, act: {}]\n",
            {{"act", "/fallback/act[0]", "FAILURE a"},
             {"act", "/fallback/act[1]", "RUNNING, SUCCESS"},
             {"act", "/fallback/act[2]", "SUCCESS"}},
            "SUCCESS", 0, {{"/fallback/act[0]", kTicks, 1}, {"/fallback/act[2]", kTicks, 0}}),
    RunCase("FallbackAllFailingGivesTheLastReason", "  fallback: [act: {}, act: {}]\n",
            {{"act", "/fallback/act[0]", "FAILURE first"},
             {"act", "/fallback/act[1]", "FAILURE second"}},
            "FAILURE second"),
    RunCase("ReactiveFallbackAnEarlierSuccessHaltsTheRunningChild",
            "  reactive_fallback: [cond: {}, act: {}]\n",
            {{"cond", "", "FAILURE x2, SUCCESS"}, {"act", "", "RUNNING"}}, "SUCCESS", 3,
            {{"act", kHalts, 1}, {"act", kTicks, 2}}),
    RunCase("ParallelSuccessThresholdHaltsTheRest",
            "  parallel: {success_threshold: 1, children: [act: {}, act: {}]}\n",
            {{"act", "/parallel/act[0]", "RUNNING x2, SUCCESS"},
             {"act", "/parallel/act[1]", "RUNNING"}},
            "SUCCESS", 3, {{"/parallel/act[1]", kHalts, 1}, {"/parallel/act[0]", kHalts, 0}}),
    RunCase("ParallelFinishedChildrenAreNotTickedAgain", "  parallel: [act: {}, act: {}]\n",
            {{"act", "/parallel/act[0]", "SUCCESS"},
             {"act", "/parallel/act[1]", "RUNNING x3, SUCCESS"}},
            "SUCCESS", 4, {{"/parallel/act[0]", kTicks, 1}}),
    RunCase("ParallelFailureThresholdFailsWithTheFailingChildsReason",
            "  parallel: [act: {}, act: {}, act: {}]\n",
            {{"act", "/parallel/act[0]", "RUNNING"},
             {"act", "/parallel/act[1]", "RUNNING, FAILURE dock_miss"},
             {"act", "/parallel/act[2]", "RUNNING"}},
            "FAILURE dock_miss", 0,
            {{"/parallel/act[0]", kHalts, 1}, {"/parallel/act[2]", kHalts, 1}}),
    // Decided by act[0]: act[1] is not started only to be halted at once.
    RunCase("ParallelFailsAsSoonAsSuccessIsImpossible",
            "  parallel: {failure_threshold: -1, children: [act: {}, act: {}]}\n",
            {{"act", "/parallel/act[0]", "FAILURE a"}, {"act", "/parallel/act[1]", "RUNNING"}},
            "FAILURE", 1, {{"/parallel/act[1]", kTicks, 0}, {"/parallel/act[1]", kHalts, 0}}),
    // search fails (target_lost -> search, from the next tick), runs,
    // succeeds -> dock misses -> search (continues its script: SUCCESS) ->
    // dock succeeds.
    RunCase("StateMachineFollowsTransitionsOnSuccessAndFailureCodes", kMachine,
            {{"act", "/state_machine/look[search]", "FAILURE target_lost, RUNNING, SUCCESS"},
             {"act", "/state_machine/latch[dock]", "FAILURE dock_miss, SUCCESS"}},
            "SUCCESS", 0, {},
            {"/state_machine/look[search] FAILURE target_lost", "/state_machine RUNNING",
             "/state_machine/look[search] RUNNING", "/state_machine/look[search] SUCCESS",
             "/state_machine/latch[dock] FAILURE dock_miss", "/state_machine/look[search] SUCCESS",
             "/state_machine/latch[dock] SUCCESS", "/state_machine SUCCESS"}),
    RunCase("StateMachineAnOutcomeWithoutTransitionEndsWithIt", kMachine,
            {{"act", "/state_machine/look[search]", "FAILURE stuck"}}, "FAILURE stuck"),
    RunCase("StateMachineBoundsTheNumberOfTransitions", R"(  state_machine:
    initial: search
    max_transitions: 5
    states:
      search: {tree: {act: {}}, on: {target_lost: search}}
)",
            {{"act", "", "FAILURE target_lost"}}, "FAILURE state_machine_limit", 0,
            {{"act", kTicks, 6}}),
    RunCase("StateMachineHaltingHaltsTheCurrentState", R"(  timeout:
    timeout_s: 0.3
    child:
      state_machine:
        initial: a
        states:
          a: {tree: {act: {}}}
)",
            {{"act", "", "RUNNING"}}, "FAILURE timeout", 0, {{"act", kHalts, 1}}),
};

CASE_TABLE(Controls, Runs, expect_run, kCases);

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
  const auto h = expect_run(
      RunCase("", "  reactive_sequence: [cond: {}, act: {}]\n",
              {{"cond", "", "SUCCESS x3, FAILURE target_lost"}, {"act", "", "RUNNING"}},
              "FAILURE target_lost", 4,
              // cond is re-checked every tick
              {{"cond", kTicks, 4}, {"act", kTicks, 3}, {"act", kStarts, 1}, {"act", kHalts, 1}}));
  EXPECT_EQ(h->trace().lines_for("act"),
            (Lines{"/reactive_sequence/act[1] RUNNING", "/reactive_sequence/act[1] HALTED"}));
}

}  // namespace
}  // namespace dock6d::exec::test
