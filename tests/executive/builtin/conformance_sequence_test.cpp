// Conformance of sequence and sequence_with_memory, tick by tick (cases
// after BehaviorTree.CPP's sequence tests; the expected ticks follow
// missions/README.md).
#include <gtest/gtest.h>

#include "tests/executive/conformance.hpp"

namespace dock6d::exec::test {
namespace {

// A halt keeps the memory variant's place too; a plain sequence restarts.
std::string halted_twice(const std::string& kind) {
  return "  retry:\n    attempts: 2\n    child:\n      reactive_sequence:\n        - cond: {}\n"
         "        - " +
         kind + ": [act: {}, act: {}]\n";
}

const TickCase kCases[] = {
    TickCase("AllSucceedingInOneTick", "  sequence: [act: {}, act: {}, act: {}]\n", {}, "SUCCESS",
             {"sequence:S act[0]:S act[1]:S act[2]:S"}),
    // cond would fail if it were ticked again
    TickCase("ResumesAtTheRunningChildWithoutRecheckingEarlierOnes",
             "  sequence: [cond: {}, act: {}]\n",
             {{"cond", "", "SUCCESS, FAILURE"}, {"act", "", "RUNNING x2, SUCCESS"}}, "SUCCESS",
             {"sequence:R cond[0]:S act[1]:R", "sequence:R act[1]:R", "sequence:S act[1]:S"}),
    TickCase("FailureStopsAndTheChildrenAfterAreNotTicked",
             "  sequence: [act: {}, act: {}, act: {}]\n",
             {{"act", "/sequence/act[1]", "FAILURE dock_miss"}}, "FAILURE dock_miss",
             {"sequence:F act[0]:S act[1]:F"}),
    // After a FAILURE the next run of `sequence` starts again from the
    // first child; `sequence_with_memory` resumes at the child that failed.
    TickCase("ANewRunAfterFailureStartsFromTheFirstChild",
             "  retry: {attempts: 2, child: {sequence: [act: {}, act: {}]}}\n",
             {{"act", "/retry/sequence/act[1]", "FAILURE x1, SUCCESS"}}, "SUCCESS",
             {"retry:R sequence:F act[0]:S act[1]:F", "retry:S sequence:S act[0]:S act[1]:S"}),
    TickCase("WithMemoryResumesAtTheFailedChild",
             "  retry: {attempts: 2, child: {sequence_with_memory: [act: {}, act: {}]}}\n",
             {{"act", "/retry/sequence_with_memory/act[1]", "FAILURE x1, SUCCESS"}}, "SUCCESS",
             {"retry:R sequence_with_memory:F act[0]:S act[1]:F",
              "retry:S sequence_with_memory:S act[1]:S"},
             {{"/retry/sequence_with_memory/act[0]", 1}}),
    TickCase("AHaltedSequenceStartsOverNextRun", halted_twice("sequence"),
             {{"cond", "", "SUCCESS, FAILURE, SUCCESS"},
              {"act", "/retry/reactive_sequence/sequence[1]/act[1]", "RUNNING x2, SUCCESS"}},
             "SUCCESS",
             {"retry:R reactive_sequence:R cond[0]:S sequence[1]:R act[0]:S act[1]:R",
              "retry:R reactive_sequence:F cond[0]:F sequence[1]:halt act[1]:halt",
              "retry:R reactive_sequence:R cond[0]:S sequence[1]:R act[0]:S act[1]:R",
              "retry:S reactive_sequence:S cond[0]:S sequence[1]:S act[1]:S"}),
    TickCase(
        "AHaltedSequenceWithMemoryResumesWhereItWas", halted_twice("sequence_with_memory"),
        {{"cond", "", "SUCCESS, FAILURE, SUCCESS"},
         {"act", "/retry/reactive_sequence/sequence_with_memory[1]/act[1]", "RUNNING x2, SUCCESS"}},
        "SUCCESS",
        {"retry:R reactive_sequence:R cond[0]:S sequence_with_memory[1]:R act[0]:S act[1]:R",
         "retry:R reactive_sequence:F cond[0]:F sequence_with_memory[1]:halt act[1]:halt",
         "retry:R reactive_sequence:R cond[0]:S sequence_with_memory[1]:R act[1]:R",
         "retry:S reactive_sequence:S cond[0]:S sequence_with_memory[1]:S act[1]:S"}),
    TickCase("WithMemoryStartsFromTheFirstChildAfterSuccess",
             "  repeat: {times: 2, child: {sequence_with_memory: [act: {}, act: {}]}}\n", {},
             "SUCCESS",
             {"repeat:R sequence_with_memory:S act[0]:S act[1]:S",
              "repeat:S sequence_with_memory:S act[0]:S act[1]:S"}),
};

CASE_TABLE(ConformanceSequence, Ticks, expect_ticks, kCases);

}  // namespace
}  // namespace dock6d::exec::test
