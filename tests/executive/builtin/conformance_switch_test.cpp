// Conformance of switch, tick by tick (cases after BehaviorTree.CPP's
// switch tests; the expected ticks follow missions/README.md).
#include <gtest/gtest.h>

#include "tests/executive/conformance.hpp"

namespace dock6d::exec::test {
namespace {

std::string switch_on(const std::string& value) {
  return "  sequence:\n    - set: {key: mode, value: " + value +
         "}\n    - switch:\n        variable: \"{mode}\"\n        cases: [fast, \"2\", true]\n"
         "        children: [act: {name: a}, act: {name: b}, act: {name: c}, act: {name: "
         "other}]\n";
}

TEST(ConformanceSwitch, PicksTheChildOfTheMatchingCase) {
  auto h = make_harness();
  const Ticks t = run_ticks(*h, switch_on("fast"));
  EXPECT_EQ(t.status, Status::kSuccess);
  EXPECT_EQ(t.ticks, (Lines{"sequence:S set[0]:S switch[1]:S a[0]:S"}));
}

TEST(ConformanceSwitch, ComparesTheValuesText) {
  auto h = make_harness();
  EXPECT_EQ(run_ticks(*h, switch_on("2")).ticks, (Lines{"sequence:S set[0]:S switch[1]:S b[1]:S"}));
  EXPECT_EQ(run_ticks(*h, switch_on("true")).ticks,
            (Lines{"sequence:S set[0]:S switch[1]:S c[2]:S"}));
}

TEST(ConformanceSwitch, NoMatchRunsTheLastChild) {
  auto h = make_harness();
  h->script_path("act", "/sequence/switch[1]/other[3]", "FAILURE no_mode");
  const Ticks t = run_ticks(*h, switch_on("slow"));
  EXPECT_EQ(t.status, Status::kFailure);
  EXPECT_EQ(t.reason.code, "no_mode");
  EXPECT_EQ(t.ticks, (Lines{"sequence:F set[0]:S switch[1]:F other[3]:F"}));
}

// The value is read every tick: a change halts the running child and
// starts the new one in the same tick.
TEST(ConformanceSwitch, AChangedValueHaltsTheRunningChild) {
  auto h = make_harness();
  h->script("act", "RUNNING x2, SUCCESS");
  const Ticks t = run_ticks(*h, switch_on("fast"), 20, [](int k, Tree& tree) {
    if (k == 2) tree.blackboard().set<std::string>("mode", "2");
  });
  EXPECT_EQ(t.status, Status::kSuccess);
  EXPECT_EQ(t.ticks,
            (Lines{"sequence:R set[0]:S switch[1]:R a[0]:R", "sequence:R switch[1]:R a[0]:R",
                   "sequence:R switch[1]:R a[0]:halt b[1]:R", "sequence:R switch[1]:R b[1]:R",
                   "sequence:S switch[1]:S b[1]:S"}));
}

TEST(ConformanceSwitch, CasesAndChildrenMustMatch) {
  auto h = make_harness();
  EXPECT_EQ(load_errors(*h,
                        "  switch: {variable: \"{failure_code}\", cases: [a, b], children: "
                        "[act: {}, act: {}]}\n"),
            "mission.yaml:5:3: 'switch' has 2 cases and 2 children (expected 3 children: one "
            "per case, in the order of cases:, then the default)\n");
  EXPECT_EQ(load_errors(*h,
                        "  switch: {variable: fast, cases: [a], children: [act: {}, act: "
                        "{}]}\n"),
            "mission.yaml:5:22: parameter 'variable' of 'switch' must be a reference, got 'fast' "
            "(expected \"{name}\")\n");
}

}  // namespace
}  // namespace dock6d::exec::test
