// Pieces the skill nodes share: a base for actions that drive the robot
// (polls the camera each tick, knows the control period), a cache of the
// kinematics of the robot's chain, bases for actions that move the arm,
// and the meaning of the parameter those all take.
#pragma once

#include <memory>

#include "executive/node.hpp"
#include "skills/control/waypoint_follower.hpp"
#include "skills/skill_context.hpp"
#include "skills/skill_nodes.hpp"
#include "world/kinematics/chain_kinematics.hpp"

namespace dock6d::skills::nodes {

using exec::Status;
using world::kinematics::ChainKinematics;

class RobotAction : public exec::StatefulActionNode {
 public:
  RobotAction(exec::NodeArgs& args, SkillContext& ctx) : StatefulActionNode(args), ctx_(ctx) {}

 protected:
  // Call at the top of on_start/on_running: polls the camera and returns the
  // seconds since the previous tick (0 on the first).
  double begin_tick() {
    ctx_.perception().poll();
    const double now = ctx_.robot().now();
    const double dt = last_tick_s_ < 0 ? 0.0 : now - last_tick_s_;
    last_tick_s_ = now;
    return dt;
  }
  void reset_tick() { last_tick_s_ = -1; }
  SkillContext& ctx_;

 private:
  double last_tick_s_ = -1;
};

// A ChainKinematics of the robot's current chain (rebuilt when it grows).
class KinematicsCache {
 public:
  const world::kinematics::ChainKinematics& get(const world::model::Chain& chain) {
    if (!kin_ || kin_->dof() != chain.dof())
      kin_ = std::make_unique<world::kinematics::ChainKinematics>(chain);
    return *kin_;
  }

 private:
  std::unique_ptr<world::kinematics::ChainKinematics> kin_;
};

// An action that moves the arm with a WaypointFollower, the wheel balancing
// the move when balance_wheel (kBalanceWheelDoc).
class ArmAction : public RobotAction {
 public:
  ArmAction(exec::NodeArgs& args, SkillContext& ctx, bool balance_wheel) : RobotAction(args, ctx) {
    follower_.set_balance(balance_wheel);
  }

 protected:
  using Move = control::WaypointFollower::State;
  // Steps the move: SUCCESS when it has arrived, FAILURE arm_stalled (with
  // stalled_why(), called only then) when it stalled, else RUNNING.
  template <class Why>
  exec::Status follow(Why&& stalled_why) {
    switch (follower_.step(ctx_.robot(), ctx_.robot().now())) {
      case Move::kArrived:
        return exec::Status::kSuccess;
      case Move::kStalled:
        return fail(codes::kArmStalled, stalled_why());
      case Move::kMoving:
        break;
    }
    return exec::Status::kRunning;
  }
  control::WaypointFollower follower_;
  KinematicsCache kin_;
};

// What every node that moves the arm takes (the Options of those nodes
// derive from it).
struct ArmOptions {
  bool balance_wheel = true;  // kBalanceWheelDoc
};

// An ArmAction whose mission parameters are O (node_declaration.hpp; an
// ArmOptions), each tick of which starts by polling the camera
// (begin_tick): the first runs start(), the later ones running().
template <class O>
class ArmNode : public ArmAction {
 public:
  using Options = O;
  ArmNode(exec::NodeArgs& args, SkillContext& ctx, const Options& o)
      : ArmAction(args, ctx, o.balance_wheel), o_(o) {}

 protected:
  virtual Status start() = 0;
  virtual Status running() = 0;
  Status on_start() final {
    reset_tick();
    begin_tick();
    return start();
  }
  Status on_running() final {
    begin_tick();
    return running();
  }
  const Options o_;
};

// The meaning of `balance_wheel`, which every node that moves the arm takes.
inline constexpr const char* kBalanceWheelDoc =
    "while the arm moves, the wheel takes up the arm's momentum about the pivot so the rig does "
    "not turn under it (skills/control/rig_balance.hpp; needs the rig's data sheet)";

}  // namespace dock6d::skills::nodes
