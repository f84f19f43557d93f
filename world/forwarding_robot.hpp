// A Robot that stands in front of another and forwards every call to it:
// the base of the robots that change a few calls of the one they wrap (the
// safety envelope, the fault injector, the calibrated robot in app/). A
// subclass overrides only the calls it changes (both joint commands as one,
// forward_joints) and reaches the wrapped robot through inner_; everything
// else goes through unchanged.
//
//   class Clamped final : public world::ForwardingRobot {
//    public:
//     using ForwardingRobot::ForwardingRobot;
//     void command_wheel_speed(double rad_s) override {
//       inner_.command_wheel_speed(std::min(rad_s, 10.0));
//     }
//   };
#pragma once

#include <string>

#include "world/robot.hpp"

namespace dock6d::world {

// A joint command as a skill gave it: targets with one speed for every joint
// (Robot::command_joints) or a speed each (command_joints_at, which keeps
// the robot's coordinated move).
struct JointCommand {
  Eigen::VectorXd target_rad;
  Eigen::VectorXd max_speed_rad_s;  // size 1 (every joint) unless per_joint
  bool per_joint = false;

  // Sends it on to `robot` the way it came.
  void send_to(Robot& robot) const {
    if (per_joint)
      robot.command_joints_at(target_rad, max_speed_rad_s);
    else
      robot.command_joints(target_rad, max_speed_rad_s[0]);
  }
};

class ForwardingRobot : public Robot {
 public:
  // `inner` must outlive this.
  explicit ForwardingRobot(Robot& inner) : inner_(inner) {}

  double now() const override { return inner_.now(); }
  void wait(double dt_s) override { inner_.wait(dt_s); }
  Eigen::VectorXd joint_positions() const override { return inner_.joint_positions(); }
  // Both joint commands go through forward_joints(), the one place a
  // subclass changes them.
  void command_joints(const Eigen::VectorXd& target_rad, double max_speed_rad_s) final {
    forward_joints({target_rad, Eigen::VectorXd::Constant(1, max_speed_rad_s), false});
  }
  void command_joints_at(const Eigen::VectorXd& target_rad,
                         const Eigen::VectorXd& max_speed_rad_s) final {
    forward_joints({target_rad, max_speed_rad_s, true});
  }
  double wheel_speed() const override { return inner_.wheel_speed(); }
  void command_wheel_speed(double rad_s) override { inner_.command_wheel_speed(rad_s); }
  std::optional<CameraFrame> camera_frame() override { return inner_.camera_frame(); }
  CameraIntrinsics camera_intrinsics() const override { return inner_.camera_intrinsics(); }
  void command_latch(bool latch) override { inner_.command_latch(latch); }
  DockStatus dock_status() const override { return inner_.dock_status(); }
  const model::Chain& chain() const override { return inner_.chain(); }
  bool aggregate_latched_module(std::string* why_not) override {
    return inner_.aggregate_latched_module(why_not);
  }
  RigInfo rig() const override { return inner_.rig(); }

 protected:
  // A joint command (either kind) on its way to the inner robot.
  virtual void forward_joints(const JointCommand& command) { command.send_to(inner_); }

  Robot& inner_;  // the wrapped robot
};

}  // namespace dock6d::world
