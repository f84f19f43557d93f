// Conformance of parallel and parallel_all, tick by tick (cases after
// BehaviorTree.CPP's parallel tests; the expected ticks follow
// missions/README.md).
#include <gtest/gtest.h>

#include "tests/executive/conformance.hpp"

namespace dock6d::exec::test {
namespace {

// Thresholds are checked after each child, in order: the first one met
// decides, and the children after it are not ticked.
const char* kFirstOutcomeDecides =
    "  parallel: {success_threshold: 1, failure_threshold: 1, children: [act: {}, act: {}]}\n";

const TickCase kCases[] = {
    TickCase("AFailingMonitorBeforeASuccessFailsIt", kFirstOutcomeDecides,
             {{"act", "/parallel/act[0]", "FAILURE target_lost"}}, "FAILURE target_lost",
             {"parallel:F act[0]:F"}),
    TickCase("ASuccessBeforeAFailureSucceedsAndTheLaterChildIsNotTicked", kFirstOutcomeDecides,
             {{"act", "/parallel/act[1]", "FAILURE target_lost"}}, "SUCCESS",
             {"parallel:S act[0]:S"}),
    TickCase(
        "ADecidedOutcomeStartsNoLaterChild",
        "  parallel: {success_threshold: 1, children: [act: {}, act: {}, act: {}]}\n",
        {{"act", "/parallel/act[0]", "RUNNING, SUCCESS"},
         {"act", "/parallel/act[1]", "RUNNING"},
         {"act", "/parallel/act[2]", "RUNNING"}},
        "SUCCESS",
        {"parallel:R act[0]:R act[1]:R act[2]:R", "parallel:S act[0]:S act[1]:halt act[2]:halt"},
        {{"/parallel/act[1]", 1}}),
    TickCase("FinishedChildrenAreNotTickedAgain", "  parallel: [act: {}, act: {}]\n",
             {{"act", "/parallel/act[1]", "RUNNING, SUCCESS"}}, "SUCCESS",
             {"parallel:R act[0]:S act[1]:R", "parallel:S act[1]:S"}),
    TickCase(
        "FailsAsSoonAsSuccessIsImpossible",
        "  parallel: {success_threshold: -1, failure_threshold: -1, children: [act: {}, act: {}, "
        "act: {}]}\n",
        {{"act", "/parallel/act[0]", "RUNNING"},
         {"act", "/parallel/act[1]", "RUNNING, FAILURE dock_miss"},
         {"act", "/parallel/act[2]", "RUNNING"}},
        "FAILURE dock_miss",
        {"parallel:R act[0]:R act[1]:R act[2]:R", "parallel:F act[0]:R+halt act[1]:F act[2]:halt"}),
    // -k means all but k-1: with 3 children, -2 is 2.
    TickCase("ANegativeThresholdIsAllButKMinusOne",
             "  parallel: {success_threshold: -2, children: [act: {}, act: {}, act: {}]}\n",
             {{"act", "/parallel/act[1]", "RUNNING"}}, "SUCCESS",
             {"parallel:S act[0]:S act[1]:R+halt act[2]:S"}),
    TickCase(
        "ANegativeFailureThresholdIsAllButKMinusOne",
        "  parallel: {success_threshold: 1, failure_threshold: -2, children: [act: {}, act: {}, "
        "act: {}]}\n",
        {{"act", "/parallel/act[0]", "FAILURE"},
         {"act", "/parallel/act[1]", "RUNNING"},
         {"act", "/parallel/act[2]", "FAILURE"}},
        "FAILURE", {"parallel:F act[0]:F act[1]:R+halt act[2]:F"}),
    TickCase("AllWaitsForEveryChildThenFailsOverTheBudget",
             "  parallel_all: [act: {}, act: {}, act: {}]\n",
             {{"act", "/parallel_all/act[0]", "RUNNING, SUCCESS"},
              {"act", "/parallel_all/act[1]", "FAILURE target_lost"},
              {"act", "/parallel_all/act[2]", "RUNNING x2, FAILURE dock_miss"}},
             "FAILURE target_lost",
             {"parallel_all:R act[0]:R act[1]:F act[2]:R", "parallel_all:R act[0]:S act[2]:R",
              "parallel_all:F act[2]:F"}),
    // the first failed child in order
    TickCase("AllSucceedsWithinTheFailureBudget",
             "  parallel_all: {failures_allowed: 1, children: [act: {}, act: {}, act: {}]}\n",
             {{"act", "/parallel_all/act[1]", "FAILURE target_lost"},
              {"act", "/parallel_all/act[2]", "RUNNING, SUCCESS"}},
             "SUCCESS", {"parallel_all:R act[0]:S act[1]:F act[2]:R", "parallel_all:S act[2]:S"}),
    TickCase("AllHaltingItHaltsTheRunningChildren",
             "  timeout: {timeout_s: 0.1, child: {parallel_all: [act: {}, cond: {}, act: {}]}}\n",
             {{"act", "", "RUNNING"}}, "FAILURE timeout",
             {"timeout:R parallel_all:R act[0]:R cond[1]:S act[2]:R",
              "timeout:F parallel_all:halt act[0]:halt act[2]:halt"}),
};

CASE_TABLE(ConformanceParallelTicks, Ticks, expect_ticks, kCases);

TEST(ConformanceParallel, AThresholdOutOfRangeSaysWhatToWrite) {
  auto h = make_harness();
  EXPECT_EQ(load_errors(*h, "  parallel: {success_threshold: -3, children: [act: {}, act: {}]}\n"),
            "mission.yaml:5:3: parameter 'success_threshold' of 'parallel' has a bad value '-3' "
            "(expected 1 to 2, the number of children, or -1 to -2: -1 for all, -k for all but "
            "k-1)\n");
  EXPECT_NE(load_errors(*h, "  parallel: {failure_threshold: 0, children: [act: {}]}\n"), "");
}

}  // namespace
}  // namespace dock6d::exec::test
