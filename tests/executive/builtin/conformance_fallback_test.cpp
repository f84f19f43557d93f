// Conformance of fallback, tick by tick (cases after BehaviorTree.CPP's
// fallback tests; the expected ticks follow missions/README.md).
#include <gtest/gtest.h>

#include "tests/executive/conformance.hpp"

namespace dock6d::exec::test {
namespace {

TEST(ConformanceFallback, TheFirstSuccessEndsItAndTheRestAreNotTicked) {
  auto h = make_harness();
  const Ticks t = run_ticks(*h, "  fallback: [cond: {}, act: {}]\n");
  EXPECT_EQ(t.status, Status::kSuccess);
  EXPECT_EQ(t.ticks, (Lines{"fallback:S cond[0]:S"}));
}

TEST(ConformanceFallback, ResumesAtTheRunningChildWithoutRetryingEarlierOnes) {
  auto h = make_harness();
  h->script("cond", "FAILURE, SUCCESS");  // would succeed if it were ticked again
  h->script("act", "RUNNING x2, SUCCESS");
  const Ticks t = run_ticks(*h, "  fallback: [cond: {}, act: {}]\n");
  EXPECT_EQ(t.status, Status::kSuccess);
  EXPECT_EQ(t.ticks,
            (Lines{"fallback:R cond[0]:F act[1]:R", "fallback:R act[1]:R", "fallback:S act[1]:S"}));
}

TEST(ConformanceFallback, AllFailingFailsWithTheLastReason) {
  auto h = make_harness();
  h->script_path("act", "/fallback/act[0]", "FAILURE target_lost");
  h->script_path("act", "/fallback/act[1]", "FAILURE dock_miss");
  const Ticks t = run_ticks(*h, "  fallback: [act: {}, act: {}]\n");
  EXPECT_EQ(t.status, Status::kFailure);
  EXPECT_EQ(t.reason.code, "dock_miss");
  EXPECT_EQ(t.reason.node, "/fallback/act[1]");
  EXPECT_EQ(t.ticks, (Lines{"fallback:F act[0]:F act[1]:F"}));
}

TEST(ConformanceFallback, ANewRunStartsFromTheFirstChild) {
  auto h = make_harness();
  h->script("cond", "FAILURE");
  h->script("act", "SUCCESS x1, FAILURE");
  const Ticks t =
      run_ticks(*h, "  keep_running_until_failure: {child: {fallback: [cond: {}, act: {}]}}\n");
  EXPECT_EQ(t.status, Status::kFailure);
  EXPECT_EQ(t.ticks, (Lines{"keep_running_until_failure:R fallback:S cond[0]:F act[1]:S",
                            "keep_running_until_failure:F fallback:F cond[0]:F act[1]:F"}));
}

TEST(ConformanceFallback, HaltingItHaltsTheRunningChildAndTheNextRunStartsOver) {
  auto h = make_harness();
  h->script("cond", "SUCCESS, FAILURE, SUCCESS");
  h->script_path("act", "/retry/reactive_sequence/fallback[1]/act[0]", "FAILURE");
  h->script_path("act", "/retry/reactive_sequence/fallback[1]/act[1]", "RUNNING x2, SUCCESS");
  const Ticks t = run_ticks(*h, R"(  retry:
    attempts: 2
    child:
      reactive_sequence:
        - cond: {}
        - fallback: [act: {}, act: {}]
)");
  EXPECT_EQ(t.status, Status::kSuccess);
  EXPECT_EQ(t.ticks, (Lines{"retry:R reactive_sequence:R cond[0]:S fallback[1]:R act[0]:F act[1]:R",
                            "retry:R reactive_sequence:F cond[0]:F fallback[1]:halt act[1]:halt",
                            "retry:R reactive_sequence:R cond[0]:S fallback[1]:R act[0]:F act[1]:R",
                            "retry:S reactive_sequence:S cond[0]:S fallback[1]:S act[1]:S"}));
}

}  // namespace
}  // namespace dock6d::exec::test
