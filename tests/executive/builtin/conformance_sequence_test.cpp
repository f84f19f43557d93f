// Conformance of sequence and sequence_with_memory, tick by tick (cases
// after BehaviorTree.CPP's sequence tests; the expected ticks follow
// missions/README.md).
#include <gtest/gtest.h>

#include "tests/executive/conformance.hpp"

namespace dock6d::exec::test {
namespace {

TEST(ConformanceSequence, AllSucceedingInOneTick) {
  auto h = make_harness();
  const Ticks t = run_ticks(*h, "  sequence: [act: {}, act: {}, act: {}]\n");
  EXPECT_EQ(t.status, Status::kSuccess);
  EXPECT_EQ(t.ticks, (Lines{"sequence:S act[0]:S act[1]:S act[2]:S"}));
}

TEST(ConformanceSequence, ResumesAtTheRunningChildWithoutRecheckingEarlierOnes) {
  auto h = make_harness();
  h->script("cond", "SUCCESS, FAILURE");  // would fail if it were ticked again
  h->script("act", "RUNNING x2, SUCCESS");
  const Ticks t = run_ticks(*h, "  sequence: [cond: {}, act: {}]\n");
  EXPECT_EQ(t.status, Status::kSuccess);
  EXPECT_EQ(t.ticks,
            (Lines{"sequence:R cond[0]:S act[1]:R", "sequence:R act[1]:R", "sequence:S act[1]:S"}));
}

TEST(ConformanceSequence, FailureStopsAndTheChildrenAfterAreNotTicked) {
  auto h = make_harness();
  h->script_path("act", "/sequence/act[1]", "FAILURE dock_miss");
  const Ticks t = run_ticks(*h, "  sequence: [act: {}, act: {}, act: {}]\n");
  EXPECT_EQ(t.status, Status::kFailure);
  EXPECT_EQ(t.reason.code, "dock_miss");
  EXPECT_EQ(t.ticks, (Lines{"sequence:F act[0]:S act[1]:F"}));
}

// After a FAILURE the next run of `sequence` starts again from the first
// child; `sequence_with_memory` resumes at the child that failed.
TEST(ConformanceSequence, ANewRunAfterFailureStartsFromTheFirstChild) {
  auto h = make_harness();
  h->script_path("act", "/retry/sequence/act[1]", "FAILURE x1, SUCCESS");
  const Ticks t = run_ticks(*h, "  retry: {attempts: 2, child: {sequence: [act: {}, act: {}]}}\n");
  EXPECT_EQ(t.status, Status::kSuccess);
  EXPECT_EQ(t.ticks, (Lines{"retry:R sequence:F act[0]:S act[1]:F",
                            "retry:S sequence:S act[0]:S act[1]:S"}));
}

TEST(ConformanceSequence, WithMemoryResumesAtTheFailedChild) {
  auto h = make_harness();
  h->script_path("act", "/retry/sequence_with_memory/act[1]", "FAILURE x1, SUCCESS");
  const Ticks t =
      run_ticks(*h, "  retry: {attempts: 2, child: {sequence_with_memory: [act: {}, act: {}]}}\n");
  EXPECT_EQ(t.status, Status::kSuccess);
  EXPECT_EQ(t.ticks, (Lines{"retry:R sequence_with_memory:F act[0]:S act[1]:F",
                            "retry:S sequence_with_memory:S act[1]:S"}));
  EXPECT_EQ(h->stats("/retry/sequence_with_memory/act[0]").ticks, 1);
}

// A halt keeps the memory variant's place too; a plain sequence restarts.
const char* kHaltedTwice = R"(  retry:
    attempts: 2
    child:
      reactive_sequence:
        - cond: {}
        - KIND: [act: {}, act: {}]
)";

std::string halted_twice(const std::string& kind) {
  std::string s = kHaltedTwice;
  s.replace(s.find("KIND"), 4, kind);
  return s;
}

TEST(ConformanceSequence, AHaltedSequenceStartsOverNextRun) {
  auto h = make_harness();
  h->script("cond", "SUCCESS, FAILURE, SUCCESS");
  h->script_path("act", "/retry/reactive_sequence/sequence[1]/act[1]", "RUNNING x2, SUCCESS");
  const Ticks t = run_ticks(*h, halted_twice("sequence"));
  EXPECT_EQ(t.status, Status::kSuccess);
  EXPECT_EQ(t.ticks, (Lines{"retry:R reactive_sequence:R cond[0]:S sequence[1]:R act[0]:S act[1]:R",
                            "retry:R reactive_sequence:F cond[0]:F sequence[1]:halt act[1]:halt",
                            "retry:R reactive_sequence:R cond[0]:S sequence[1]:R act[0]:S act[1]:R",
                            "retry:S reactive_sequence:S cond[0]:S sequence[1]:S act[1]:S"}));
}

TEST(ConformanceSequence, AHaltedSequenceWithMemoryResumesWhereItWas) {
  auto h = make_harness();
  h->script("cond", "SUCCESS, FAILURE, SUCCESS");
  h->script_path("act", "/retry/reactive_sequence/sequence_with_memory[1]/act[1]",
                 "RUNNING x2, SUCCESS");
  const Ticks t = run_ticks(*h, halted_twice("sequence_with_memory"));
  EXPECT_EQ(t.status, Status::kSuccess);
  EXPECT_EQ(
      t.ticks,
      (Lines{"retry:R reactive_sequence:R cond[0]:S sequence_with_memory[1]:R act[0]:S act[1]:R",
             "retry:R reactive_sequence:F cond[0]:F sequence_with_memory[1]:halt act[1]:halt",
             "retry:R reactive_sequence:R cond[0]:S sequence_with_memory[1]:R act[1]:R",
             "retry:S reactive_sequence:S cond[0]:S sequence_with_memory[1]:S act[1]:S"}));
}

TEST(ConformanceSequence, WithMemoryStartsFromTheFirstChildAfterSuccess) {
  auto h = make_harness();
  const Ticks t =
      run_ticks(*h, "  repeat: {times: 2, child: {sequence_with_memory: [act: {}, act: {}]}}\n");
  EXPECT_EQ(t.status, Status::kSuccess);
  EXPECT_EQ(t.ticks, (Lines{"repeat:R sequence_with_memory:S act[0]:S act[1]:S",
                            "repeat:S sequence_with_memory:S act[0]:S act[1]:S"}));
}

}  // namespace
}  // namespace dock6d::exec::test
