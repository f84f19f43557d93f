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

TEST(ConformanceParallel, AFailingMonitorBeforeASuccessFailsIt) {
  auto h = make_harness();
  h->script_path("act", "/parallel/act[0]", "FAILURE target_lost");
  const Ticks t = run_ticks(*h, kFirstOutcomeDecides);
  EXPECT_EQ(t.status, Status::kFailure);
  EXPECT_EQ(t.reason.code, "target_lost");
  EXPECT_EQ(t.ticks, (Lines{"parallel:F act[0]:F"}));
}

TEST(ConformanceParallel, ASuccessBeforeAFailureSucceedsAndTheLaterChildIsNotTicked) {
  auto h = make_harness();
  h->script_path("act", "/parallel/act[1]", "FAILURE target_lost");
  const Ticks t = run_ticks(*h, kFirstOutcomeDecides);
  EXPECT_EQ(t.status, Status::kSuccess);
  EXPECT_EQ(t.ticks, (Lines{"parallel:S act[0]:S"}));
}

TEST(ConformanceParallel, ADecidedOutcomeStartsNoLaterChild) {
  auto h = make_harness();
  h->script_path("act", "/parallel/act[0]", "RUNNING, SUCCESS");
  h->script_path("act", "/parallel/act[1]", "RUNNING");
  h->script_path("act", "/parallel/act[2]", "RUNNING");
  const Ticks t =
      run_ticks(*h, "  parallel: {success_threshold: 1, children: [act: {}, act: {}, act: {}]}\n");
  EXPECT_EQ(t.status, Status::kSuccess);
  EXPECT_EQ(t.ticks, (Lines{"parallel:R act[0]:R act[1]:R act[2]:R",
                            "parallel:S act[0]:S act[1]:halt act[2]:halt"}));
  EXPECT_EQ(h->stats("/parallel/act[1]").ticks, 1);
}

TEST(ConformanceParallel, FinishedChildrenAreNotTickedAgain) {
  auto h = make_harness();
  h->script_path("act", "/parallel/act[1]", "RUNNING, SUCCESS");
  const Ticks t = run_ticks(*h, "  parallel: [act: {}, act: {}]\n");
  EXPECT_EQ(t.status, Status::kSuccess);
  EXPECT_EQ(t.ticks, (Lines{"parallel:R act[0]:S act[1]:R", "parallel:S act[1]:S"}));
}

TEST(ConformanceParallel, FailsAsSoonAsSuccessIsImpossible) {
  auto h = make_harness();
  h->script_path("act", "/parallel/act[0]", "RUNNING");
  h->script_path("act", "/parallel/act[1]", "RUNNING, FAILURE dock_miss");
  h->script_path("act", "/parallel/act[2]", "RUNNING");
  const Ticks t = run_ticks(
      *h,
      "  parallel: {success_threshold: -1, failure_threshold: -1, children: [act: {}, act: {}, "
      "act: {}]}\n");
  EXPECT_EQ(t.status, Status::kFailure);
  EXPECT_EQ(t.reason.code, "dock_miss");
  EXPECT_EQ(t.ticks, (Lines{"parallel:R act[0]:R act[1]:R act[2]:R",
                            "parallel:F act[0]:R+halt act[1]:F act[2]:halt"}));
}

// -k means all but k-1: with 3 children, -2 is 2.
TEST(ConformanceParallel, ANegativeThresholdIsAllButKMinusOne) {
  auto h = make_harness();
  h->script_path("act", "/parallel/act[1]", "RUNNING");
  const Ticks t =
      run_ticks(*h, "  parallel: {success_threshold: -2, children: [act: {}, act: {}, act: {}]}\n");
  EXPECT_EQ(t.status, Status::kSuccess);
  EXPECT_EQ(t.ticks, (Lines{"parallel:S act[0]:S act[1]:R+halt act[2]:S"}));
  h->script_path("act", "/parallel/act[0]", "FAILURE");
  h->script_path("act", "/parallel/act[2]", "FAILURE");
  const Ticks f = run_ticks(*h,
                            "  parallel: {success_threshold: 1, failure_threshold: -2, children: "
                            "[act: {}, act: {}, act: {}]}\n");
  EXPECT_EQ(f.status, Status::kFailure);
  EXPECT_EQ(f.ticks, (Lines{"parallel:F act[0]:F act[1]:R+halt act[2]:F"}));
}

TEST(ConformanceParallel, AThresholdOutOfRangeSaysWhatToWrite) {
  auto h = make_harness();
  EXPECT_EQ(load_errors(*h, "  parallel: {success_threshold: -3, children: [act: {}, act: {}]}\n"),
            "mission.yaml:5:3: parameter 'success_threshold' of 'parallel' has a bad value '-3' "
            "(expected 1 to 2, the number of children, or -1 to -2: -1 for all, -k for all but "
            "k-1)\n");
  EXPECT_NE(load_errors(*h, "  parallel: {failure_threshold: 0, children: [act: {}]}\n"), "");
}

TEST(ConformanceParallelAll, WaitsForEveryChildThenFailsOverTheBudget) {
  auto h = make_harness();
  h->script_path("act", "/parallel_all/act[0]", "RUNNING, SUCCESS");
  h->script_path("act", "/parallel_all/act[1]", "FAILURE target_lost");
  h->script_path("act", "/parallel_all/act[2]", "RUNNING x2, FAILURE dock_miss");
  const Ticks t = run_ticks(*h, "  parallel_all: [act: {}, act: {}, act: {}]\n");
  EXPECT_EQ(t.status, Status::kFailure);
  EXPECT_EQ(t.reason.code, "target_lost");  // the first failed child in order
  EXPECT_EQ(t.ticks, (Lines{"parallel_all:R act[0]:R act[1]:F act[2]:R",
                            "parallel_all:R act[0]:S act[2]:R", "parallel_all:F act[2]:F"}));
}

TEST(ConformanceParallelAll, SucceedsWithinTheFailureBudget) {
  auto h = make_harness();
  h->script_path("act", "/parallel_all/act[1]", "FAILURE target_lost");
  h->script_path("act", "/parallel_all/act[2]", "RUNNING, SUCCESS");
  const Ticks t = run_ticks(
      *h, "  parallel_all: {failures_allowed: 1, children: [act: {}, act: {}, act: {}]}\n");
  EXPECT_EQ(t.status, Status::kSuccess);
  EXPECT_EQ(t.ticks,
            (Lines{"parallel_all:R act[0]:S act[1]:F act[2]:R", "parallel_all:S act[2]:S"}));
}

TEST(ConformanceParallelAll, HaltingItHaltsTheRunningChildren) {
  auto h = make_harness();
  h->script("act", "RUNNING");
  const Ticks t = run_ticks(
      *h, "  timeout: {timeout_s: 0.1, child: {parallel_all: [act: {}, cond: {}, act: {}]}}\n");
  EXPECT_EQ(t.status, Status::kFailure);
  EXPECT_EQ(t.reason.code, "timeout");
  EXPECT_EQ(t.ticks, (Lines{"timeout:R parallel_all:R act[0]:R cond[1]:S act[2]:R",
                            "timeout:F parallel_all:halt act[0]:halt act[2]:halt"}));
}

}  // namespace
}  // namespace dock6d::exec::test
