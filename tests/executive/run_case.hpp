// Whole scripted runs for the semantics tests (controls_test.cpp,
// decorators_test.cpp): a table row names the tree, the stand-ins'
// scripts and what the run must give, read from RunResult and the
// stand-ins' counts; expect_run() runs it in a fresh harness.
//
//   const RunCase kCases[] = {
//       RunCase("AllFailingGivesTheLastReason", "  fallback: [act: {}, act: {}]\n",
//               {{"act", "/fallback/act[1]", "FAILURE second"}}, "FAILURE second")};
//   CASE_TABLE(Fallback, Runs, expect_run, kCases);  // case_table.hpp
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "tests/executive/case_table.hpp"
#include "tests/executive/exec_test_nodes.hpp"

namespace dock6d::exec::test {

// One count of the stand-ins of a type, or of the one at a path.
struct StandInCount {
  std::string node;                  // a type or a path
  int testing::StandInStats::*what;  // ticks, starts or halts
  int value;
};

struct RunCase {
  RunCase(const char* name, std::string tree, std::vector<Scripted> scripts,
          const std::string& outcome, long ticks = 0, std::vector<StandInCount> counts = {},
          Lines trace = {})
      : name(name),
        tree(std::move(tree)),
        scripts(std::move(scripts)),
        outcome(parse_outcome(outcome)),
        ticks(ticks),
        counts(std::move(counts)),
        trace(std::move(trace)) {}

  const char* name;                  // the test's name
  std::string tree;                  // the lines under tree:
  std::vector<Scripted> scripts;     // the stand-ins' scripts
  Outcome outcome;                   // the run's status (and code)
  long ticks;                        // the run's ticks; not checked when 0
  std::vector<StandInCount> counts;  // stand-ins' counts after the run
  Lines trace;                       // the whole trace; not checked when empty
};

inline void PrintTo(const RunCase& c, std::ostream* os) { *os << c.name; }

inline constexpr auto kTicks = &testing::StandInStats::ticks;
inline constexpr auto kStarts = &testing::StandInStats::starts;
inline constexpr auto kHalts = &testing::StandInStats::halts;

// Runs one case in a fresh harness and checks everything it names; the
// harness is returned for checks the row cannot say.
inline std::unique_ptr<testing::MissionHarness> expect_run(const RunCase& c) {
  auto h = make_harness();
  apply(*h, c.scripts);
  const RunResult r = h->run_text(mission_text(c.tree));
  EXPECT_EQ(r.status, c.outcome.status);
  if (!c.outcome.code.empty()) {
    EXPECT_EQ(r.reason.code, c.outcome.code);
  }
  if (c.ticks > 0) {
    EXPECT_EQ(r.ticks, c.ticks);
  }
  for (const StandInCount& n : c.counts) EXPECT_EQ(h->stats(n.node).*n.what, n.value) << n.node;
  if (!c.trace.empty()) {
    EXPECT_EQ(h->trace().lines(), c.trace);
  }
  return h;
}

}  // namespace dock6d::exec::test
