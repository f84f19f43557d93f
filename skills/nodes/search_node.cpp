// search: Algorithm 1 lines 12-14 as a node over control::SearchController
// (skills/control/wheel_control.hpp). It reads the camera (is the marker
// seen?) and the wheel speed, and commands the wheel.
#include <fmt/format.h>

#include "skills/control/wheel_control.hpp"
#include "skills/nodes/all_nodes.hpp"
#include "skills/nodes/wheel_action.hpp"
#include "skills/nodes/wheel_params.hpp"

namespace dock6d::skills::nodes {
namespace {

class Search final : public WheelAction {
 public:
  // What a mission sets (the meanings are in declaration()).
  struct Options {
    control::SearchOptions search{.wheel = {.ramp_rate_rad_s2 = 4.0}};
    double timeout_s = 400;
    int confirm_frames = 2;
    FaultWatchOptions watch;
  };

  // The node type: its parameters, with Options{} as their defaults, their
  // ranges and meanings.
  static Declaration<Search> declare() {
    using O = Options;
    using control::SearchOptions;
    return Declaration<Search>(
               "search",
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
        .param("timeout_s", &O::timeout_s, "fail with code marker_not_found after this long",
               above(0))
        .param("confirm_frames", &O::confirm_frames, "frames in a row with the marker seen",
               at_least(1))
        .with(fault_watch<O>(&O::watch,
                             "no camera frame this long: hold the wheel still (turning blind "
                             "may pass the marker unseen)"))
        .returns({codes::kMarkerNotFound, control::kCameraSilent, control::kWheelFault});
  }

  Search(exec::NodeArgs& a, SkillContext& ctx, const Options& o)
      : WheelAction(a, ctx, o.watch), o_(o) {}

 private:
  void start() override {
    controller_ = control::SearchController(o_.search);
    seen_in_a_row_ = 0;
    frames_ = 0;
  }
  std::string doing() const override {
    return fmt::format("searching ({} jumps)", controller_.jumps());
  }
  Status step(double dt, bool fresh) override {
    Perception& p = ctx_.perception();
    world::Robot& robot = ctx_.robot();
    if (fresh) {
      ++frames_;
      ctx_.last_blob_error_px = p.blob().error_px();
      seen_in_a_row_ = p.blob().seen ? seen_in_a_row_ + 1 : 0;
      if (seen_in_a_row_ >= o_.confirm_frames) return Status::kSuccess;  // keep the wheel as it is
    }
    // Look before turning: the marker may be in view already.
    if (frames_ < o_.confirm_frames + 1 && elapsed() < 1.0) return Status::kRunning;
    if (elapsed() > o_.timeout_s)
      return fail(
          codes::kMarkerNotFound,
          fmt::format(
              "marker not seen in {} s of search ({} jumps, ramps at {:.1f} rad/s^2 by the end)",
              o_.timeout_s, controller_.jumps(), controller_.ramp_rate_rad_s2()));
    const double measured = robot.wheel_speed();
    return command_wheel(controller_.step(robot.now(), dt, measured), measured);
  }

  const Options o_;
  control::SearchController controller_;
  int seen_in_a_row_ = 0;
  int frames_ = 0;
};

}  // namespace

const NodeDeclaration& search_node() { return declaration_of<Search>(); }

}  // namespace dock6d::skills::nodes
