// Conformance of fallback, tick by tick (cases after BehaviorTree.CPP's
// fallback tests; the expected ticks follow missions/README.md).
#include <gtest/gtest.h>

#include "tests/executive/conformance.hpp"

namespace dock6d::exec::test {
namespace {

const TickCase kCases[] = {
    TickCase("TheFirstSuccessEndsItAndTheRestAreNotTicked", "  fallback: [cond: {}, act: {}]\n", {},
             "SUCCESS", {"fallback:S cond[0]:S"}),
    // cond would succeed if it were ticked again
    TickCase("ResumesAtTheRunningChildWithoutRetryingEarlierOnes",
             "  fallback: [cond: {}, act: {}]\n",
             {{"cond", "", "FAILURE, SUCCESS"}, {"act", "", "RUNNING x2, SUCCESS"}}, "SUCCESS",
             {"fallback:R cond[0]:F act[1]:R", "fallback:R act[1]:R", "fallback:S act[1]:S"}),
    TickCase("AllFailingFailsWithTheLastReason", "  fallback: [act: {}, act: {}]\n",
             {{"act", "/fallback/act[0]", "FAILURE target_lost"},
              {"act", "/fallback/act[1]", "FAILURE dock_miss"}},
             "FAILURE dock_miss", {"fallback:F act[0]:F act[1]:F"}, {}, "/fallback/act[1]"),
    TickCase("ANewRunStartsFromTheFirstChild",
             "  keep_running_until_failure: {child: {fallback: [cond: {}, act: {}]}}\n",
             {{"cond", "", "FAILURE"}, {"act", "", "SUCCESS x1, FAILURE"}}, "FAILURE",
             {"keep_running_until_failure:R fallback:S cond[0]:F act[1]:S",
              "keep_running_until_failure:F fallback:F cond[0]:F act[1]:F"}),
    TickCase("HaltingItHaltsTheRunningChildAndTheNextRunStartsOver", R"(  retry:
    attempts: 2
    child:
      reactive_sequence:
        - cond: {}
        - fallback: [act: {}, act: {}]
)",
             {{"cond", "", "SUCCESS, FAILURE, SUCCESS"},
              {"act", "/retry/reactive_sequence/fallback[1]/act[0]", "FAILURE"},
              {"act", "/retry/reactive_sequence/fallback[1]/act[1]", "RUNNING x2, SUCCESS"}},
             "SUCCESS",
             {"retry:R reactive_sequence:R cond[0]:S fallback[1]:R act[0]:F act[1]:R",
              "retry:R reactive_sequence:F cond[0]:F fallback[1]:halt act[1]:halt",
              "retry:R reactive_sequence:R cond[0]:S fallback[1]:R act[0]:F act[1]:R",
              "retry:S reactive_sequence:S cond[0]:S fallback[1]:S act[1]:S"}),
};

CASE_TABLE(ConformanceFallback, Ticks, expect_ticks, kCases);

}  // namespace
}  // namespace dock6d::exec::test
