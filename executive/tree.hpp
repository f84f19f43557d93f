// A loaded mission: the root node, the top blackboard scope, the context
// (clock, trace sinks) and the mission's run settings. Built by the loader
// (loader.hpp); ticked by whoever drives time.
//
//   auto loaded = load_mission_file("missions/demo_executive.yaml", registry);
//   if (!loaded.ok()) { print(loaded.diagnostics); return 2; }
//   Tree& tree = *loaded.tree;
//   RunResult r = run_simulated(tree);           // executive-only missions
//
// A robot-driven run instead gives the tree the robot's clock
// (tree.set_clock(&robot_clock)) and calls tree.tick() once per control
// step, stepping the world in between.
#pragma once

#include <map>
#include <memory>
#include <string>

#include "executive/blackboard.hpp"
#include "executive/clock.hpp"
#include "executive/node.hpp"

namespace dock6d::exec {

class Tree {
 public:
  explicit Tree(std::string mission);
  ~Tree();
  Tree(const Tree&) = delete;
  Tree& operator=(const Tree&) = delete;

  Status tick() { return root_->tick(); }
  // Halts a RUNNING tree (every RUNNING node is told once).
  void halt() { root_->halt(); }

  const std::string& mission() const { return mission_; }
  Node& root() const { return *root_; }
  Blackboard& blackboard() { return blackboard_; }
  TreeContext& context() { return context_; }
  // The tree starts on its own SimulatedClock (sim_clock()); switch to another here.
  void set_clock(const Clock* clock) { context_.set_clock(clock); }
  SimulatedClock& sim_clock() { return sim_clock_; }

  // From the mission file: `tick_period_s` (default 0.05) and `max_time_s` (default 600).
  double tick_period_s = 0.05;
  double max_time_s = 600.0;
  // From `safety:`: the robot's safety limits the mission sets, by name
  // (the run that drives a robot reads them; the executive only keeps them).
  std::map<std::string, double> safety_limits;
  // From `calibration:`: the calibration file the skills see the robot
  // through, resolved against the mission file's folder (empty: none; the
  // run reads it, and its --calibration overrides it).
  std::string calibration_file;

  void set_root(std::unique_ptr<Node> root) { root_ = std::move(root); }
  void set_mission(std::string mission) { mission_ = std::move(mission); }

 private:
  std::string mission_;
  SimulatedClock sim_clock_;
  TreeContext context_;
  Blackboard blackboard_;
  std::unique_ptr<Node> root_;  // last: destroyed before what it points to
};

struct RunResult {
  Status status = Status::kIdle;  // SUCCESS or FAILURE
  FailureReason reason;           // for FAILURE
  double sim_time_s = 0.0;
  long ticks = 0;
};

// Runs the tree on its own SimulatedClock: tick, advance tick_period_s, until
// the root finishes or max_time_s passes (then the tree is halted and the run
// fails with code "mission_timeout").
RunResult run_simulated(Tree& tree);

}  // namespace dock6d::exec
