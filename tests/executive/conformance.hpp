// Tick-by-tick runs for the conformance tests (conformance_*_test.cpp):
// what every node returned on each tick and which nodes were halted,
// read from the nodes' tick counts (Node::counts), so a node that returns
// the same status twice shows on both ticks, unlike the trace.
//
//   auto h = make_harness();
//   h->script_path("act", "/sequence/act[1]", "RUNNING, SUCCESS");
//   Ticks t = run_ticks(*h, "  sequence: [cond: {}, act: {}]\n");
//   EXPECT_EQ(t.ticks, (Lines{"sequence:R cond[0]:S act[1]:R",
//                             "sequence:S act[1]:S"}));
//
// Most cases are rows of a table (TickCase) run by expect_ticks():
//
//   const TickCase kCases[] = {
//       TickCase("ResumesAtTheRunningChild", "  sequence: [cond: {}, act: {}]\n",
//                {{"act", "/sequence/act[1]", "RUNNING, SUCCESS"}}, "SUCCESS",
//                {"sequence:R cond[0]:S act[1]:R", "sequence:S act[1]:S"})};
//   CASE_TABLE(ConformanceSequenceTicks, Ticks, expect_ticks, kCases);  // case_table.hpp
//
// One string per tick, nodes in tree order by label: `label:R`, `:S`, `:F`
// for the status the node returned, `label:halt` for a halt while RUNNING,
// `label:R+halt` for both in one tick.
#pragma once

#include <gtest/gtest.h>

#include <functional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "tests/executive/case_table.hpp"
#include "tests/executive/exec_test_nodes.hpp"

namespace dock6d::exec::test {

struct Ticks {
  std::vector<std::string> ticks;  // one per tick
  Status status = Status::kIdle;   // the root's status after the last tick
  FailureReason reason;            // the root's reason for FAILURE
  std::unique_ptr<Tree> tree;      // the tree, for counts and the blackboard
};

namespace detail {
inline void collect(const Node& n, std::vector<const Node*>& out) {
  out.push_back(&n);
  for (const auto& c : n.children()) collect(*c, out);
}
inline char letter(const TickCounts& before, const TickCounts& after) {
  if (after.running > before.running) return 'R';
  if (after.successes > before.successes) return 'S';
  if (after.failures > before.failures) return 'F';
  return '?';
}
}  // namespace detail

// Loads `tree` (the lines under tree:) with the harness's registry and
// ticks it until the root finishes or max_ticks ticks. `before_tick(k,
// tree)` runs before tick k (0-based), e.g. to change the blackboard.
inline Ticks run_ticks(testing::MissionHarness& h, const std::string& tree, int max_ticks = 20,
                       const std::function<void(int, Tree&)>& before_tick = {}) {
  LoadResult loaded = load_mission_text(mission_text(tree), "mission.yaml", h.registry());
  if (!loaded.ok()) throw std::runtime_error("mission does not load:\n" + loaded.report());
  Ticks out;
  out.tree = std::move(loaded.tree);
  Tree& t = *out.tree;
  t.context().set_log([](std::string_view, const Node&, std::string_view) {});
  std::vector<const Node*> nodes;
  detail::collect(t.root(), nodes);
  for (int k = 0; k < max_ticks; ++k) {
    t.sim_clock().set(k * t.tick_period_s);
    if (before_tick) before_tick(k, t);
    std::vector<TickCounts> before;
    for (const Node* n : nodes) before.push_back(n->counts());
    out.status = t.tick();
    std::string line;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      const TickCounts& now = nodes[i]->counts();
      const bool ticked = now.ticks > before[i].ticks;
      const bool halted = now.halts > before[i].halts;
      if (!ticked && !halted) continue;
      if (!line.empty()) line += ' ';
      line += nodes[i]->label() + ':';
      if (ticked) line += detail::letter(before[i], now);
      if (ticked && halted) line += '+';
      if (halted) line += "halt";
    }
    out.ticks.push_back(line);
    if (is_done(out.status)) break;
  }
  if (out.status == Status::kFailure) out.reason = t.root().failure();
  return out;
}

// The loader's report for a mission that must not load ("" if it loads).
inline std::string load_errors(testing::MissionHarness& h, const std::string& tree) {
  return load_mission_text(mission_text(tree), "mission.yaml", h.registry()).report();
}

// One conformance case: the tree, its scripts, and what the run must give.
struct TickCase {
  TickCase(const char* name, std::string tree, std::vector<Scripted> scripts,
           const std::string& outcome, std::vector<std::string> ticks,
           std::vector<std::pair<std::string, int>> node_ticks = {}, std::string failed_node = "")
      : name(name),
        tree(std::move(tree)),
        scripts(std::move(scripts)),
        outcome(parse_outcome(outcome)),
        ticks(std::move(ticks)),
        node_ticks(std::move(node_ticks)),
        failed_node(std::move(failed_node)) {}

  const char* name;                                     // the test's name
  std::string tree;                                     // the lines under tree:
  std::vector<Scripted> scripts;                        // the stand-ins' scripts
  Outcome outcome;                                      // the root's status (and code) at the end
  std::vector<std::string> ticks;                       // one line per tick; not checked when empty
  std::vector<std::pair<std::string, int>> node_ticks;  // ticks a type or path got
  std::string failed_node;  // the node the failure names; not checked when empty
};

inline void PrintTo(const TickCase& c, std::ostream* os) { *os << c.name; }

// Runs one case in a fresh harness and checks everything it names.
inline void expect_ticks(const TickCase& c) {
  auto h = make_harness();
  apply(*h, c.scripts);
  const Ticks t = run_ticks(*h, c.tree);
  EXPECT_EQ(t.status, c.outcome.status);
  if (!c.outcome.code.empty()) {
    EXPECT_EQ(t.reason.code, c.outcome.code);
  }
  if (!c.ticks.empty()) {
    EXPECT_EQ(t.ticks, c.ticks);
  }
  if (!c.failed_node.empty()) {
    EXPECT_EQ(t.reason.node, c.failed_node);
  }
  for (const auto& [node, ticks] : c.node_ticks) EXPECT_EQ(h->stats(node).ticks, ticks) << node;
}

}  // namespace dock6d::exec::test
