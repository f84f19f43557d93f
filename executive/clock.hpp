// The clock a tree reads time from, injected so that simulated runs are
// deterministic and wall-clock runs are real time.
//
// Nodes read time through NodeContext::now_s(); nothing in the executive
// calls the system clock directly. A SimulatedClock only moves when its
// owner (the run loop, or the physics world stepping) advances it. Skills
// that run against a simulated robot should give the tree a Clock whose
// now_s() is the robot's time.
#pragma once

#include <chrono>

namespace dock6d::exec {

class Clock {
 public:
  virtual ~Clock() = default;
  // Seconds since the clock's epoch (the start of the run for the built-ins).
  virtual double now_s() const = 0;
  // True if time only moves when advanced explicitly (simulation). Async
  // actions then wait for their computation at the next tick instead of
  // polling, so that traces do not depend on how fast the machine is.
  virtual bool deterministic() const = 0;
};

class SimulatedClock final : public Clock {
 public:
  explicit SimulatedClock(double start_s = 0.0) : now_s_(start_s) {}
  double now_s() const override { return now_s_; }
  bool deterministic() const override { return true; }
  void advance(double dt_s) { now_s_ += dt_s; }
  void set(double t_s) { now_s_ = t_s; }

 private:
  double now_s_;
};

class WallClock final : public Clock {
 public:
  WallClock() : start_(std::chrono::steady_clock::now()) {}
  double now_s() const override {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  bool deterministic() const override { return false; }

 private:
  std::chrono::steady_clock::time_point start_;
};

}  // namespace dock6d::exec
