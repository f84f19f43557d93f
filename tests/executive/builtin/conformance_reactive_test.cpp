// Conformance of reactive_sequence and reactive_fallback, tick by tick
// (cases after BehaviorTree.CPP's reactive tests; the expected ticks
// follow missions/README.md), the load-time refusal of several children
// that can be RUNNING, and the tick counts the trace does not show.
#include <gtest/gtest.h>

#include "tests/executive/conformance.hpp"

namespace dock6d::exec::test {
namespace {

const TickCase kCases[] = {
    TickCase("SequenceRechecksItsConditionsEveryTick",
             "  reactive_sequence: [cond: {}, cond: {}, act: {}]\n",
             {{"act", "", "RUNNING x2, SUCCESS"}}, "SUCCESS",
             {"reactive_sequence:R cond[0]:S cond[1]:S act[2]:R",
              "reactive_sequence:R cond[0]:S cond[1]:S act[2]:R",
              "reactive_sequence:S cond[0]:S cond[1]:S act[2]:S"}),
    TickCase("SequenceHaltsTheRunningChildWhenAConditionFails",
             "  reactive_sequence: [cond: {}, cond: {}, act: {}]\n",
             {{"cond", "/reactive_sequence/cond[1]", "SUCCESS, FAILURE target_lost"},
              {"act", "", "RUNNING"}},
             "FAILURE target_lost",
             {"reactive_sequence:R cond[0]:S cond[1]:S act[2]:R",
              "reactive_sequence:F cond[0]:S cond[1]:F act[2]:halt"}),
    TickCase("FallbackHaltsTheRunningChildWhenAConditionSucceeds",
             "  reactive_fallback: [cond: {}, act: {}]\n",
             {{"cond", "", "FAILURE x2, SUCCESS"}, {"act", "", "RUNNING"}}, "SUCCESS",
             {"reactive_fallback:R cond[0]:F act[1]:R", "reactive_fallback:R cond[0]:F act[1]:R",
              "reactive_fallback:S cond[0]:S act[1]:halt"}),
    TickCase("FallbackFailsWhenTheRunningChildFails", "  reactive_fallback: [cond: {}, act: {}]\n",
             {{"cond", "", "FAILURE"}, {"act", "", "RUNNING, FAILURE dock_miss"}},
             "FAILURE dock_miss",
             {"reactive_fallback:R cond[0]:F act[1]:R", "reactive_fallback:F cond[0]:F act[1]:F"}),
    // One asynchronous child between synchronous ones is fine: the ones
    // after it run once it has succeeded.
    TickCase("OneRunningChildAmongSynchronousOnes",
             "  reactive_sequence: [cond: {}, act: {}, cond: {}, set: {key: x, value: 1}]\n",
             {{"act", "", "RUNNING, SUCCESS"}}, "SUCCESS",
             {"reactive_sequence:R cond[0]:S act[1]:R",
              "reactive_sequence:S cond[0]:S act[1]:S cond[2]:S set[3]:S"}),
};

CASE_TABLE(ConformanceReactiveTicks, Ticks, expect_ticks, kCases);

TEST(ConformanceReactive, TwoChildrenThatCanRunAreRefusedAtLoadTime) {
  auto h = make_harness();
  h->script("act", "SUCCESS");  // a stand-in for an action can be scripted RUNNING
  EXPECT_EQ(load_errors(*h, "  reactive_sequence: [cond: {}, act: {}, wait: {duration_s: 1}]\n"),
            "mission.yaml:5:3: 'reactive_sequence' has 2 children that can return RUNNING "
            "(act[1], wait[2]): the first would restart every tick after it succeeded and halt "
            "the next, so the node would never end (expected at most one such child, with "
            "conditions and synchronous actions around it; put asynchronous steps in a "
            "sequence as one child)\n");
  EXPECT_NE(load_errors(*h, "  reactive_fallback: [act: {}, sequence: [cond: {}, act: {}]]\n"), "");
  // A retry can be RUNNING between attempts even around a condition.
  EXPECT_NE(load_errors(*h, "  reactive_sequence: [retry: {child: {cond: {}}}, act: {}]\n"), "");
  // ... but not with a single attempt.
  EXPECT_EQ(load_errors(*h,
                        "  reactive_sequence: [retry: {attempts: 1, child: {cond: {}}}, "
                        "act: {}]\n"),
            "");
  // Synchronous composites are fine, and so is the suggested rewrite.
  EXPECT_EQ(load_errors(*h,
                        "  reactive_sequence: [sequence: [cond: {}, set: {key: x, value: 1}], "
                        "sequence: [act: {}, wait: {duration_s: 1}]]\n"),
            "");
}

// The trace logs status changes only: a condition failing three ticks in a
// row is one FAILURE line. Its tick counts see every tick.
TEST(ConformanceReactive, TickCountsSeeEveryTickTheTraceMerges) {
  auto h = make_harness();
  h->script("cond", "FAILURE x3, SUCCESS");
  h->script("act", "RUNNING");
  const RunResult r = h->run_text(mission_text("  reactive_fallback: [cond: {}, act: {}]\n"));
  EXPECT_EQ(r.status, Status::kSuccess);
  EXPECT_EQ(h->trace().lines_for("cond"),
            (Lines{"/reactive_fallback/cond[0] FAILURE scripted_failure",
                   "/reactive_fallback/cond[0] SUCCESS"}));
  const TickCounts& c = h->tree().root().children()[0]->counts();
  EXPECT_EQ(c.ticks, 4);
  EXPECT_EQ(c.failures, 3);
  EXPECT_EQ(c.successes, 1);
  const TickCounts& a = h->tree().root().children()[1]->counts();
  EXPECT_EQ(a.running, 3);
  EXPECT_EQ(a.halts, 1);
  EXPECT_EQ(counts_jsonl(h->tree().root()),
            R"({"node":"/reactive_fallback","ticks":4,"running":3,"success":1,"failure":0,"halts":0}
{"node":"/reactive_fallback/cond[0]","ticks":4,"running":0,"success":1,"failure":3,"halts":0}
{"node":"/reactive_fallback/act[1]","ticks":3,"running":3,"success":0,"failure":0,"halts":1}
)");
}

}  // namespace
}  // namespace dock6d::exec::test
