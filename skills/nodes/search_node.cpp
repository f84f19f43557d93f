// search: Algorithm 1 lines 12-14 as a node over control::SearchController
// (skills/control/wheel_control.hpp). It reads the camera (is the marker
// seen?) and the wheel speed, and commands the wheel.
#include <fmt/format.h>

#include "skills/control/fault_watch.hpp"
#include "skills/control/wheel_control.hpp"
#include "skills/nodes/all_nodes.hpp"
#include "skills/nodes/robot_action.hpp"
#include "skills/nodes/wheel_params.hpp"

namespace dock6d::skills::nodes {
namespace {

using exec::Status;

class Search final : public RobotAction {
 public:
  // What a mission sets (the meanings are in declaration()).
  struct Options {
    control::SearchOptions search{.wheel = {.ramp_rate_rad_s2 = 4.0}};
    double timeout_s = 400;
    int confirm_frames = 2;
    control::CameraWatchOptions camera;
    control::WheelWatchOptions wheel_watch;
  };

  // The node type: its parameters, with Options{} as their defaults, their
  // ranges and meanings.
  static const Declaration<Search>& declaration() {
    using O = Options;
    using control::SearchOptions;
    static const auto d =
        Declaration<Search>("search", exec::NodeKind::kAction,
                            "Algorithm 1 lines 12-14: turns the rig (wheel jumps to v_max, gentle "
                            "ramps back) until the marker is seen")
            .with(wheel_limits<O>(member(&O::search, &SearchOptions::wheel)))
            .param("coast_s", member(&O::search, &SearchOptions::coast_s),
                   "after a jump, let the rig coast this long before ramping back", at_least(0))
            .param("direction", member(&O::search, &SearchOptions::direction),
                   "+1: turn the way an upward jump does; -1: the other way")
            .param("slow_after_jumps", member(&O::search, &SearchOptions::slow_after_jumps),
                   "halve the ramp rate after every this many jumps without the marker (a valley "
                   "of the orbit slips the rig back on fast ramps; 0: never)",
                   at_least(0))
            .param("min_ramp_rate_rad_s2", member(&O::search, &SearchOptions::min_ramp_rate_rad_s2),
                   "the ramp rate is not halved below this", above(0))
            .param("timeout_s", &O::timeout_s, "fail with code timeout after this long", above(0))
            .param("confirm_frames", &O::confirm_frames, "frames in a row with the marker seen",
                   at_least(1))
            .param("camera_pause_s",
                   member(&O::camera, &control::CameraWatchOptions::pause_after_s),
                   "no camera frame this long: hold the wheel still (turning blind may pass the "
                   "marker unseen)",
                   above(0))
            .param("camera_silent_s",
                   member(&O::camera, &control::CameraWatchOptions::give_up_after_s),
                   "no camera frame this long: fail with code camera_silent", above(0))
            .param("wheel_lag_s", member(&O::wheel_watch, &control::WheelWatchOptions::lag_s),
                   "the wheel's reading off its command by more than wheel_tolerance_rad_s this "
                   "long: fail with code wheel_fault",
                   above(0))
            .param("wheel_tolerance_rad_s",
                   member(&O::wheel_watch, &control::WheelWatchOptions::tolerance_rad_s),
                   "how far the wheel's reading may be off its command", above(0));
    return d;
  }

  Search(exec::NodeArgs& a, SkillContext& ctx, const Options& o) : RobotAction(a, ctx), o_(o) {}

 private:
  Status on_start() override {
    reset_tick();
    controller_ = control::SearchController(o_.search);
    seen_in_a_row_ = 0;
    frames_ = 0;
    last_sequence_ = ctx_.perception().frame_sequence();
    camera_ = control::CameraWatch(o_.camera);
    wheel_watch_ = control::WheelWatch(o_.wheel_watch, ctx_.robot().rig().wheel_max_speed_rad_s);
    held_rad_s_ = -1;  // nothing commanded yet
    return on_running();
  }
  Status on_running() override {
    const double dt = begin_tick();
    Perception& p = ctx_.perception();
    world::Robot& robot = ctx_.robot();
    const bool fresh = p.frame_sequence() != last_sequence_;
    camera_.step(robot.now(), fresh);
    if (camera_.given_up())
      return fail(control::kCameraSilent,
                  fmt::format("no camera frame for {:.1f} s while searching ({} jumps)",
                              camera_.silent_for_s(), controller_.jumps()));
    if (camera_.silent()) {
      // Turning blind could pass the marker unseen: hold the wheel (a
      // constant speed does not turn the rig) until frames come again.
      const double measured = robot.wheel_speed();
      return command_wheel(held_rad_s_ < 0 ? measured : held_rad_s_, measured);
    }
    if (fresh) {
      last_sequence_ = p.frame_sequence();
      ++frames_;
      ctx_.last_blob_error_px = p.blob().error_px();
      seen_in_a_row_ = p.blob().seen ? seen_in_a_row_ + 1 : 0;
      if (seen_in_a_row_ >= o_.confirm_frames) return Status::kSuccess;  // keep the wheel as it is
    }
    // Look before turning: the marker may be in view already.
    if (frames_ < o_.confirm_frames + 1 && elapsed() < 1.0) return Status::kRunning;
    if (elapsed() > o_.timeout_s)
      return fail(
          codes::kTimeout,
          fmt::format(
              "marker not seen in {} s of search ({} jumps, ramps at {:.1f} rad/s^2 by the end)",
              o_.timeout_s, controller_.jumps(), controller_.ramp_rate_rad_s2()));
    const double measured = robot.wheel_speed();
    return command_wheel(controller_.step(robot.now(), dt, measured), measured);
  }

  // Commands the wheel and watches that its reading (`measured`, this
  // tick's) follows: FAILURE wheel_fault when it has not, for wheel_lag_s;
  // else RUNNING.
  Status command_wheel(double rad_s, double measured) {
    world::Robot& robot = ctx_.robot();
    robot.command_wheel_speed(rad_s);
    held_rad_s_ = rad_s;
    wheel_watch_.step(robot.now(), rad_s, measured);
    if (wheel_watch_.faulty()) return fail(control::kWheelFault, wheel_watch_.why());
    return Status::kRunning;
  }

  const Options o_;
  control::CameraWatch camera_;
  control::WheelWatch wheel_watch_;
  double held_rad_s_ = 0;
  control::SearchController controller_;
  int seen_in_a_row_ = 0;
  int frames_ = 0;
  std::uint64_t last_sequence_ = 0;
};

}  // namespace

const NodeDeclaration& search_node() { return Search::declaration(); }

}  // namespace dock6d::skills::nodes
