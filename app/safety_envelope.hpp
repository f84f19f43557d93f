// The safety envelope: a world::Robot that wraps the backend's (sim or hardware)
// and stands between it and every skill, so that nothing a skill commands
// leaves the robot unsafe. It is the one place the limits are kept:
//
// - joint position and speed limits (the chain's, from the chain file):
//   targets are clamped into [lower + margin, upper - margin], speeds to the
//   joint's max_speed_rad_s;
// - wheel speed and acceleration limits: commands are clamped into
//   [0, wheel max] (the rig's data sheet) and slewed at wheel_max_accel_rad_s2;
// - a watchdog: when no skill has called the robot (read or command) for
//   watchdog_s while the arm is still on its way to a target, the arm holds
//   where it is;
// - a contact guard: the end dock touching something unlatched while a joint
//   stays more than contact_tracking_error_rad behind where it was sent for
//   contact_hold_s (the arm pressing into the target beyond the capture
//   envelope instead of sliding into it) stops the robot;
// - a rig-speed guard: the rig's angle is not observable through the robot
//   interface, so its speed is predicted from the wheel's reaction (momentum
//   about the pivot: a wheel speed change dw turns the rig at
//   -I_wheel / I_rig * dw, the pivot's kinetic friction slowing it); a
//   predicted speed above rig_max_speed_rad_s stops the robot;
// - the abort (stop()): skill commands are ignored from then on; the arm
//   retraces the way it came (the joint configurations it passed through,
//   newest first, a collision-free path by construction) unless a module is
//   latched (then it holds, so as not to drag the target), and the wheel is
//   brought to rest at wheel_rest_accel_rad_s2 (a ramp gentle enough that the
//   rig keeps its place against the pivot's static friction).
//
// Every intervention is an Event (time, guard, cause) — but a clamp of
// less than 0.01 rad or 0.5 rad/s, which is routine, is applied unlogged;
// the run loop drains
// them with take_events() into the trace. After a stop the run loop keeps
// calling wait() until at_rest(), then ends the run `safety_stop: <cause>`.
#pragma once

#include <Eigen/Core>
#include <deque>
#include <string>
#include <vector>

#include "world/forwarding_robot.hpp"
#include "world/hardware/hardware_file.hpp"

namespace dock6d::tools {

struct SafetyLimits {
  double joint_margin_rad = 0.0;             // targets kept this far inside the chain's limits
  double wheel_max_accel_rad_s2 = 4000;      // slew of the wheel command (the motor: about 190)
  double watchdog_s = 1.0;                   // silence of the skills before the arm holds
  double contact_tracking_error_rad = 0.25;  // a joint this far behind its command, in contact
  double contact_hold_s = 0.5;               // ... for this long: pressing beyond the envelope
  double rig_max_speed_rad_s = 0.2;          // predicted rig speed that stops the robot
  double rig_inertia_kg_m2 = 0.5;            // the rig about its pivot (for the prediction)
  double rig_friction_n_m = 0.015;           // the pivot's kinetic friction (for the prediction)
  double retract_speed_rad_s = 0.3;          // the abort's joint speed
  double wheel_rest_accel_rad_s2 = 2.0;      // the abort's wheel ramp down
  double breadcrumb_rad = 0.05;              // spacing of the recorded way back
};

// Each limit by name, for a mission's `safety:` key (app/mission_run.cpp)
// and `dock6d nodes`: its member of SafetyLimits and what it means.
struct SafetyLimitField {
  const char* name;
  double SafetyLimits::*member;
  const char* meaning;
};
const std::vector<SafetyLimitField>& safety_limit_fields();

// `base` with a hardware file's `safety:` limits set on it (the robot's
// own limits; a mission's `safety:` key is applied after them, so it wins
// for a limit both give). A name that is no limit throws
// world::io::YamlError at its key, with a did-you-mean.
SafetyLimits with_named_limits(SafetyLimits base,
                               const std::vector<world::hardware::NamedLimit>& limits);

class SafetyEnvelope final : public world::ForwardingRobot {
 public:
  struct Event {
    double t_s = 0;
    std::string guard;  // joint_limit, wheel_limit, watchdog, contact, rig_speed, stop
    std::string cause;  // what happened, in words
    bool stop = false;  // the intervention stopped the robot
  };

  explicit SafetyEnvelope(world::Robot& inner, SafetyLimits limits = {});

  // The calls the envelope guards; now(), camera_intrinsics(), chain() and
  // rig() go to `inner` unchanged.
  void wait(double dt_s) override;
  Eigen::VectorXd joint_positions() const override;
  double wheel_speed() const override;
  void command_wheel_speed(double rad_s) override;
  std::optional<world::CameraFrame> camera_frame() override;
  void command_latch(bool latch) override;
  world::DockStatus dock_status() const override;
  bool aggregate_latched_module(std::string* why_not) override;

  // The abort: from a guard, or from outside (the run loop on a dead module).
  // A second stop keeps the first cause. `retract` false: the arm holds
  // where it is rather than retracing its way (a dead module's joints
  // cannot follow the way back), the wheel still comes to rest.
  void stop(const std::string& guard, const std::string& cause, bool retract = true);
  bool stopped() const { return stopped_; }
  // "<guard>: <cause>" of the stop; "" before one.
  std::string stop_reason() const;
  // After a stop: the arm is back (or holding, latched) and the wheel at rest.
  bool at_rest() const;
  // The interventions since the last call, oldest first.
  std::vector<Event> take_events();
  // The rig's speed as the wheel's reaction predicts it (rad/s, about the pivot).
  double predicted_rig_speed_rad_s() const { return rig_speed_rad_s_; }
  const SafetyLimits& limits() const { return limits_; }

 private:
  // Both joint commands: targets clamped into the limits, speeds to the
  // joints' (unless stopped: then ignored).
  void forward_joints(const world::JointCommand& command) override;
  void note(const std::string& guard, const std::string& cause, bool stop = false);
  void touched(double t_s) { last_call_s_ = t_s; }
  Eigen::VectorXd clamp_targets(const Eigen::VectorXd& target_rad);
  double clamp_speed(int joint, double rad_s) const;
  Eigen::VectorXd last_q_or(const Eigen::VectorXd& fallback) const;
  void send_wheel(double rad_s);
  void remember_way(const Eigen::VectorXd& q);
  void predict_rig(double wheel_reading_rad_s);
  void advance_setpoint(double dt_s);
  void guard(double dt_s);
  void abort_step(double dt_s);

  SafetyLimits limits_;
  std::vector<Event> events_;
  // The arm.
  Eigen::VectorXd sent_rad_;              // the last target sent on
  Eigen::VectorXd setpoint_rad_;          // where the joints should be by now
  Eigen::VectorXd setpoint_rad_s_;        // the speeds they were sent at
  Eigen::VectorXd last_q_rad_;            // the skills' latest joint reading
  std::vector<bool> clamped_;             // a joint whose target is being clamped (logged once)
  std::deque<Eigen::VectorXd> way_back_;  // configurations passed through, newest last
  double last_call_s_ = 0;
  bool holding_ = false;        // the watchdog holds the arm
  double behind_since_s_ = -1;  // in contact and behind since
  // The wheel.
  double wheel_target_rad_s_ = 0;  // what the skill asked for
  double wheel_out_rad_s_ = 0;     // what was sent on
  double wheel_out_s_ = 0;         // when
  bool wheel_clamped_ = false;
  double last_wheel_reading_ = 0;
  double last_wheel_reading_s_ = -1;  // < 0: none yet
  double rig_speed_rad_s_ = 0;
  // The abort.
  bool stopped_ = false;
  std::string stop_guard_, stop_cause_;
  bool retracting_ = false;
  double retrace_since_s_ = 0;
};

}  // namespace dock6d::tools
