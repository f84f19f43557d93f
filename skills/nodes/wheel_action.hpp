// What search and center share, declared once for both: they turn the rig
// with the wheel while watching the camera and the wheel
// (skills/control/fault_watch.hpp). The watches' options and their
// parameters, and WheelAction, a base that runs the watches around each
// tick and commands the wheel.
#pragma once

#include <fmt/format.h>

#include <cstdint>
#include <string>

#include "skills/control/fault_watch.hpp"
#include "skills/nodes/node_declaration.hpp"
#include "skills/nodes/robot_action.hpp"

namespace dock6d::skills::nodes {

// The camera's and the wheel's watches.
struct FaultWatchOptions {
  control::CameraWatchOptions camera;
  control::WheelWatchOptions wheel;
};

// For Declaration::with: declares camera_pause_s (meaning `pause_meaning`:
// what holding the wheel still spares the node), camera_silent_s,
// wheel_lag_s and wheel_tolerance_rad_s, bound to the members of
// watch(options) (a member pointer or a member(...) path into Options).
template <class Options, class Field>
auto fault_watch(Field watch, std::string pause_meaning) {
  return [watch, pause_meaning](auto& d) {
    const auto camera = member_of<Options>(watch, &FaultWatchOptions::camera);
    const auto wheel = member_of<Options>(watch, &FaultWatchOptions::wheel);
    using control::CameraWatchOptions;
    using control::WheelWatchOptions;
    d.param("camera_pause_s", member_of<Options>(camera, &CameraWatchOptions::pause_after_s),
            pause_meaning, above(0))
        .param("camera_silent_s", member_of<Options>(camera, &CameraWatchOptions::give_up_after_s),
               "no camera frame this long: fail with code camera_silent", above(0))
        .param("wheel_lag_s", member_of<Options>(wheel, &WheelWatchOptions::lag_s),
               "the wheel's reading off its command by more than wheel_tolerance_rad_s this "
               "long: fail with code wheel_fault",
               above(0))
        .param("wheel_tolerance_rad_s",
               member_of<Options>(wheel, &WheelWatchOptions::tolerance_rad_s),
               "how far the wheel's reading may be off its command", above(0));
  };
}

// An action that turns the rig with the wheel. Each tick it polls the
// camera and steps the watches: no camera frame for camera_silent_s fails
// it with camera_silent; no frame for camera_pause_s holds the wheel where
// it is (a constant speed does not turn the rig) until frames come again;
// otherwise the node steps. Its wheel commands go through command_wheel,
// which fails it with wheel_fault when the wheel does not follow.
class WheelAction : public RobotAction {
 public:
  WheelAction(exec::NodeArgs& args, SkillContext& ctx, const FaultWatchOptions& watch)
      : RobotAction(args, ctx), watch_(watch) {}

 protected:
  // The node's own start (its controllers), before the first step.
  virtual void start() = 0;
  // A tick with the camera alive: dt_s since the previous tick, fresh when
  // a new frame came (frame_sequence() is then the new one's).
  virtual exec::Status step(double dt_s, bool fresh) = 0;
  // What the node was doing, for the camera_silent message ("while ...").
  virtual std::string doing() const = 0;

  // Commands the wheel and watches that its reading (`measured`, this
  // tick's) follows: FAILURE wheel_fault when it has not, for wheel_lag_s;
  // else RUNNING.
  exec::Status command_wheel(double rad_s, double measured) {
    world::Robot& robot = ctx_.robot();
    robot.command_wheel_speed(rad_s);
    held_rad_s_ = rad_s;
    wheel_watch_.step(robot.now(), rad_s, measured);
    if (wheel_watch_.faulty()) return fail(control::kWheelFault, wheel_watch_.why());
    return exec::Status::kRunning;
  }
  // The wheel speed last commanded (-1: none yet).
  double held_rad_s() const { return held_rad_s_; }

 private:
  exec::Status on_start() final {
    reset_tick();
    start();
    last_sequence_ = ctx_.perception().frame_sequence();
    camera_ = control::CameraWatch(watch_.camera);
    wheel_watch_ = control::WheelWatch(watch_.wheel, ctx_.robot().rig().wheel_max_speed_rad_s);
    held_rad_s_ = -1;  // nothing commanded yet
    return on_running();
  }
  exec::Status on_running() final {
    const double dt = begin_tick();
    Perception& p = ctx_.perception();
    world::Robot& robot = ctx_.robot();
    const bool fresh = p.frame_sequence() != last_sequence_;
    camera_.step(robot.now(), fresh);
    if (camera_.given_up())
      return fail(control::kCameraSilent, fmt::format("no camera frame for {:.1f} s while {}",
                                                      camera_.silent_for_s(), doing()));
    if (camera_.silent()) {
      const double measured = robot.wheel_speed();
      return command_wheel(held_rad_s_ < 0 ? measured : held_rad_s_, measured);
    }
    if (fresh) last_sequence_ = p.frame_sequence();
    return step(dt, fresh);
  }

  const FaultWatchOptions watch_;
  control::CameraWatch camera_;
  control::WheelWatch wheel_watch_;
  double held_rad_s_ = 0;
  std::uint64_t last_sequence_ = 0;
};

}  // namespace dock6d::skills::nodes
