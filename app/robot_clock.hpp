// The tree's clock is the robot's (world::Robot::now()): in the ODE world
// time moves only when the world steps, so the clock is deterministic; on
// the hardware it is the wall clock, and it is not.
#pragma once

#include "executive/clock.hpp"
#include "world/robot.hpp"

namespace dock6d::tools {

class RobotClock final : public exec::Clock {
 public:
  RobotClock(const world::Robot& robot, bool deterministic)
      : robot_(robot), deterministic_(deterministic) {}
  double now_s() const override { return robot_.now(); }
  bool deterministic() const override { return deterministic_; }

 private:
  const world::Robot& robot_;
  bool deterministic_;
};

}  // namespace dock6d::tools
