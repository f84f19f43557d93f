// Conformance of the decorators and of the pre- and post-conditions every
// node takes, tick by tick (cases after BehaviorTree.CPP's decorator and
// pre/post-condition tests; the expected ticks follow missions/README.md).
#include <gtest/gtest.h>

#include "tests/executive/conformance.hpp"

namespace dock6d::exec::test {
namespace {

// Pre-conditions are read when a node would start; the node is not ticked.
std::string guarded(bool done, bool forbidden) {
  return std::string("  sequence:\n    - set: {key: done, value: ") + (done ? "true" : "false") +
         "}\n    - set: {key: forbidden, value: " + (forbidden ? "true" : "false") +
         "}\n    - act: {name: guarded, success_if: \"{done}\", failure_if: \"{forbidden}\"}\n"
         "    - cond: {}\n";
}

const TickCase kCases[] = {
    TickCase("InverterPassesRunningAndSwapsTheOutcome", "  inverter: {child: {act: {}}}\n",
             {{"act", "", "RUNNING, SUCCESS"}}, "FAILURE inverted",
             {"inverter:R act:R", "inverter:F act:S"}),
    TickCase("RetryRerunsAFailedChildFromTheNextTick", "  retry: {attempts: 3, child: {act: {}}}\n",
             {{"act", "", "FAILURE x2, SUCCESS"}}, "SUCCESS",
             {"retry:R act:F", "retry:R act:F", "retry:S act:S"}),
    TickCase("RepeatStopsAtTheFirstFailure", "  repeat: {times: 3, child: {act: {}}}\n",
             {{"act", "", "SUCCESS x1, FAILURE dock_miss"}}, "FAILURE dock_miss",
             {"repeat:R act:S", "repeat:F act:F"}),
    TickCase("TimeoutHaltsTheChild", "  timeout: {timeout_s: 0.2, child: {act: {}}}\n",
             {{"act", "", "RUNNING"}}, "FAILURE timeout",
             {"timeout:R act:R", "timeout:R act:R", "timeout:F act:halt"}),
    TickCase("DelayWaitsThenTicksTheChildInTheSameTick",
             "  delay: {delay_s: 0.2, child: {act: {}}}\n", {{"act", "", "RUNNING, SUCCESS"}},
             "SUCCESS", {"delay:R", "delay:R", "delay:R act:R", "delay:S act:S"}),
    TickCase("DelayHaltedWhileWaitingNeverStartsTheChild",
             "  timeout: {timeout_s: 0.1, child: {delay: {delay_s: 1, child: {act: {}}}}}\n",
             {{"act", "", "SUCCESS"}}, "FAILURE", {"timeout:R delay:R", "timeout:F delay:halt"},
             {{"act", 0}}),
    TickCase("RunOnceThenSkips", "  repeat: {times: 3, child: {run_once: {child: {act: {}}}}}\n",
             {{"act", "", "RUNNING, SUCCESS"}}, "SUCCESS",
             {"repeat:R run_once:R act:R", "repeat:R run_once:S act:S", "repeat:R run_once:S",
              "repeat:S run_once:S"},
             {{"act", 2}}),
    TickCase("RunOnceWithoutSkipRepeatsTheFirstOutcome",
             "  retry: {attempts: 3, child: {run_once: {then_skip: false, child: {act: {}}}}}\n",
             {{"act", "", "FAILURE dock_miss, SUCCESS"}}, "FAILURE dock_miss",
             {"retry:R run_once:F act:F", "retry:R run_once:F", "retry:F run_once:F"}),
    TickCase("RunOnceSkipsEvenAfterAFailure",
             "  retry: {attempts: 3, child: {run_once: {child: {act: {}}}}}\n",
             {{"act", "", "FAILURE dock_miss"}}, "SUCCESS",
             {"retry:R run_once:F act:F", "retry:S run_once:S"}),
    TickCase("KeepRunningUntilFailureRerunsAfterEachSuccess",
             "  keep_running_until_failure: {child: {act: {}}}\n",
             {{"act", "", "RUNNING, SUCCESS x2, FAILURE target_lost"}}, "FAILURE target_lost",
             {"keep_running_until_failure:R act:R", "keep_running_until_failure:R act:S",
              "keep_running_until_failure:R act:S", "keep_running_until_failure:F act:F"}),
    // act would fail if it were ticked: the guard decides, it is not ticked
    TickCase("PreconditionSuccessIfSkipsTheNodeAsSucceeded", guarded(true, false),
             {{"act", "", "FAILURE"}}, "SUCCESS",
             {"sequence:S set[0]:S set[1]:S guarded[2]:S cond[3]:S"}, {{"act", 0}}),
    TickCase("PreconditionFailureIfFailsTheNodeAndWinsOverSuccessIf", guarded(true, true),
             {{"act", "", "SUCCESS"}}, "FAILURE precondition_failed",
             {"sequence:F set[0]:S set[1]:S guarded[2]:F"}, {{"act", 0}}, "/sequence/guarded[2]"),
    TickCase("PreconditionFalseGuardsTickTheNode", guarded(false, false), {{"act", "", "SUCCESS"}},
             "SUCCESS", {}, {{"act", 1}}),
};

CASE_TABLE(ConformanceDecoratorTicks, Ticks, expect_ticks, kCases);

// The guard's message names the entry that stopped the node.
TEST(ConformancePreconditions, FailureIfSaysWhichEntryStoppedTheNode) {
  auto h = make_harness();
  h->script("act", "SUCCESS");
  EXPECT_EQ(run_ticks(*h, guarded(true, true)).reason.message,
            "failure_if {forbidden} is true, not started");
}

TEST(ConformancePreconditions, AnEntryWithNoValueYetIsFalse) {
  auto h = make_harness();
  h->script("act", "SUCCESS");
  const Ticks t = run_ticks(*h, R"(  repeat:
    times: 2
    child:
      sequence:
        - act: {success_if: "{done}"}
        - set: {key: done, value: true}
)");
  EXPECT_EQ(t.status, Status::kSuccess);
  EXPECT_EQ(t.ticks, (Lines{"repeat:R sequence:S act[0]:S set[1]:S",
                            "repeat:S sequence:S act[0]:S set[1]:S"}));
  EXPECT_EQ(h->stats("act").ticks, 1);  // the second run skips it
}

TEST(ConformancePreconditions, ApplyToControlNodesInTheMappingForm) {
  auto h = make_harness();
  h->script("act", "FAILURE");  // what the inner sequence would do if it ran
  const Ticks t = run_ticks(*h, R"(  sequence:
    - set: {key: docked, value: true}
    - sequence: {success_if: "{docked}", children: [act: {}, act: {}]}
)");
  EXPECT_EQ(t.status, Status::kSuccess);
  EXPECT_EQ(t.ticks, (Lines{"sequence:S set[0]:S sequence[1]:S"}));
}

TEST(ConformancePreconditions, AreNotReadWhileTheNodeRuns) {
  auto h = make_harness();
  h->script("act", "RUNNING x2, SUCCESS");
  const Ticks t = run_ticks(*h,
                            "  sequence:\n    - set: {key: stop, value: false}\n"
                            "    - act: {failure_if: \"{stop}\"}\n",
                            20, [](int k, Tree& tree) {
                              if (k == 1) tree.blackboard().set("stop", true);
                            });
  EXPECT_EQ(t.status, Status::kSuccess);
  EXPECT_EQ(t.ticks,
            (Lines{"sequence:R set[0]:S act[1]:R", "sequence:R act[1]:R", "sequence:S act[1]:S"}));
}

TEST(ConformancePostconditions, WriteOnSuccessOrOnFailure) {
  auto h = make_harness();
  h->script_path("act", "/sequence/fallback[0]/act[0]", "FAILURE dock_miss");
  const Ticks t = run_ticks(*h, R"(  sequence:
    - fallback:
        - act: {on_failure: {misses: 1, last: miss}}
        - act: {on_success: {docked: true, last: dock}}
    - check: {key: "{docked}", op: eq, value: true}
    - check: {key: "{misses}", op: eq, value: 1}
)");
  EXPECT_EQ(t.status, Status::kSuccess) << t.reason.message;
  EXPECT_EQ(*t.tree->blackboard().get_if<std::string>("last"), "dock");
}

TEST(ConformancePostconditions, AreNotWrittenWhenAGuardDecides) {
  auto h = make_harness();
  const Ticks t = run_ticks(*h, R"(  sequence:
    - set: {key: skip, value: true}
    - act: {success_if: "{skip}", on_success: {ran: true}}
)");
  EXPECT_EQ(t.status, Status::kSuccess);
  EXPECT_EQ(t.tree->blackboard().find("ran"), nullptr);
}

TEST(ConformanceConditions, BadConditionsAreRefusedAtLoadTime) {
  auto h = make_harness();
  EXPECT_EQ(load_errors(*h, "  act: {success_if: true}\n"),
            "mission.yaml:5:21: 'success_if' of 'act' must be a reference to a bool entry, got "
            "'true' (expected \"{name}\")\n");
  EXPECT_EQ(load_errors(*h, "  act: {failure_if: \"{failure_code}\"}\n"),
            "mission.yaml:5:21: reference '{failure_code}' is a string entry, but 'failure_if' "
            "of 'act' is bool (expected a bool entry)\n");
  EXPECT_EQ(load_errors(*h, "  sequence: [probe: {out: x}, act: {on_success: {x: fast}}]\n"),
            "mission.yaml:5:53: 'on_success' of 'act' writes string to 'x', which holds double "
            "(expected a double value)\n");
  EXPECT_EQ(load_errors(*h, "  act: {on_failure: 3}\n"),
            "mission.yaml:5:21: 'on_failure' of 'act' must be a mapping, got '3' (expected "
            "name: value pairs to write)\n");
}

}  // namespace
}  // namespace dock6d::exec::test
