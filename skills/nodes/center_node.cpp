// center: Algorithm 1 lines 2-11 as a node over the wheel controllers of
// skills/control/wheel_control.hpp (JumpCentring, or the paper's simulation
// PD). It reads the camera (blob error E, and the tag for aim: dock) and the
// wheel speed, and commands the wheel.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "skills/control/wheel_control.hpp"
#include "skills/nodes/all_nodes.hpp"
#include "skills/nodes/wheel_action.hpp"
#include "skills/nodes/wheel_params.hpp"

namespace dock6d::skills::nodes {
namespace {

class Center final : public WheelAction {
 public:
  // What a mission sets (the meanings are in declaration()). The wheel limits
  // and delta_px are both controllers'; jump and pd hold the rest of each.
  struct Options {
    // 1.5 rad/s^2 (was 2.5): on a loose pivot (hardware_like's friction at
    // 0.6 of nominal, a table that is not level) the 2.5 ramp back after a
    // jump slipped the rig back farther than the jump moved it; the jump was
    // then judged the wrong way and the next one flung the marker out of view.
    control::WheelLimits wheel{.ramp_rate_rad_s2 = 1.5};
    std::string mode = "jump";
    double delta_px = 12.0;
    std::string aim = "marker";
    control::JumpCentringOptions jump{.wheel = {}, .v_f_rad_s = 2.0};  // its wheel: the above
    control::PdCentringOptions pd;
    double timeout_s = 150;
    FaultWatchOptions watch;
  };

  // The node type: its parameters, with Options{} as their defaults, their
  // ranges and meanings.
  static Declaration<Center> declare() {
    using O = Options;
    using control::JumpCentringOptions;
    using control::PdCentringOptions;
    return Declaration<Center>(
               "center",
               "Algorithm 1 lines 2-11: centres the marker in image x (E <= delta) by "
               "wheel jumps (mode jump) or the paper's simulation PD (mode pd)")
        .with(wheel_limits<O>(&O::wheel))
        .param("mode", &O::mode, "jump (Algorithm 1) or pd (the paper's simulation controller)",
               one_of({"jump", "pd"}))
        .param("delta_px", &O::delta_px, "centred when E <= delta_px", above(0))
        .param("aim", &O::aim,
               "marker (the paper's E) or dock: the target dock's centre seen through its tag "
               "(the marker when the tag is not seen), so the dock lands in the end dock's plane",
               one_of({"marker", "dock"}))
        .param("v_f_rad_s", member(&O::jump, &JumpCentringOptions::v_f_rad_s),
               "first jump (the paper starts at 1)", above(0))
        .param("v_f_growth_rad_s", member(&O::jump, &JumpCentringOptions::v_f_growth_rad_s),
               "added to v_f when a jump made no progress (line 7)", at_least(0))
        .param("v_f_max_rad_s", member(&O::jump, &JumpCentringOptions::v_f_max_rad_s),
               "largest jump", above(0))
        .param("settle_s", member(&O::jump, &JumpCentringOptions::settle_s),
               "the marker must keep still this long before a jump is judged", at_least(0))
        .param("progress_px", member(&O::jump, &JumpCentringOptions::progress_px),
               "E must drop this much to count as progress", at_least(0))
        .param("proportional", member(&O::jump, &JumpCentringOptions::proportional),
               "size jumps from the learnt response (false: the paper's pure ladder)")
        .param("kp", member(&O::pd, &PdCentringOptions::kp), "pd: rad/s of wheel speed per px")
        .param("kd", member(&O::pd, &PdCentringOptions::kd), "pd: rad/s per px/s")
        .param("pd_base_rad_s", member(&O::pd, &PdCentringOptions::base_rad_s),
               "pd: wheel speed around which it works")
        .param("pd_sign", member(&O::pd, &PdCentringOptions::sign),
               "pd: +1 if more wheel speed moves the marker to +x")
        .param("timeout_s", &O::timeout_s, "fail with code not_centred after this long", above(0))
        .with(fault_watch<O>(&O::watch,
                             "no camera frame this long: hold the wheel still (no frames is "
                             "not the marker out of view)"))
        .returns(
            {codes::kTargetLost, codes::kNotCentred, control::kCameraSilent, control::kWheelFault});
  }

  Center(exec::NodeArgs& a, SkillContext& ctx, const Options& o)
      : WheelAction(a, ctx, o.watch), o_(o), jump_(o.jump), pd_(o.pd) {
    jump_.wheel = pd_.wheel = o.wheel;
    jump_.delta_px = pd_.delta_px = o.delta_px;
    pd_.sign = o.pd.sign >= 0 ? 1 : -1;
    if (o_.aim != "marker" && o_.aim != "dock")
      throw exec::BuildError("aim must be marker or dock (got '" + o_.aim + "')");
  }

 private:
  // Signed image-x error of the frame: the marker's, or (aim: dock) the
  // target dock's centre seen through the tag (tag pose * the data sheet's
  // dock-in-tag, projected), which puts the dock itself in the plane of the
  // end dock. Frames without the tag use the marker and the last measured
  // marker-to-dock offset.
  double signed_error(Perception& p) {
    const double marker = p.blob().signed_error_x_px();
    if (o_.aim != "dock") return marker;
    const auto& tag = p.tag();
    if (tag) {
      const Eigen::Vector3d d = (tag->tag_in_camera * ctx_.target().dock_in_tag).translation();
      if (d.z() > 1e-3) {
        const double e = p.intrinsics().fx * d.x() / d.z();
        if (std::isfinite(marker)) {
          marker_to_dock_px_ = e - marker;
          have_offset_ = true;
        }
        return e;
      }
    }
    return std::isfinite(marker) && have_offset_ ? marker + marker_to_dock_px_ : marker;
  }

  void start() override {
    have_offset_ = false;
    jump_controller_ = control::JumpCentring(jump_);
    pd_controller_ = control::PdCentring(pd_);
  }
  std::string doing() const override {
    return fmt::format("centring (the wheel held at {:.1f} rad/s, {} jumps)",
                       std::max(held_rad_s(), 0.0), jump_controller_.jumps());
  }
  Status step(double dt, bool fresh) override {
    Perception& p = ctx_.perception();
    world::Robot& robot = ctx_.robot();
    const double now = robot.now();
    control::BlobReading reading;
    if (fresh) {
      reading.fresh = true;
      reading.signed_error_px = signed_error(p);
      ctx_.last_blob_error_px = p.blob().error_px();
    }
    if (o_.mode == "pd") {
      const double measured = robot.wheel_speed();
      if (const Status s = command_wheel(pd_controller_.step(now, dt, reading, measured), measured);
          s != Status::kRunning)
        return s;
      if (pd_controller_.state() == control::PdCentring::State::kCentred) return Status::kSuccess;
      if (pd_controller_.state() == control::PdCentring::State::kLost)
        return fail(codes::kTargetLost, "the marker left the view while centring (pd)");
    } else {
      const double measured = robot.wheel_speed();
      if (const Status s =
              command_wheel(jump_controller_.step(now, dt, reading, measured), measured);
          s != Status::kRunning)
        return s;
      if (jump_controller_.state() == control::JumpCentring::State::kCentred)
        return Status::kSuccess;
      if (jump_controller_.state() == control::JumpCentring::State::kLost)
        return fail(codes::kTargetLost,
                    fmt::format("the marker left the view while centring ({} jumps)",
                                jump_controller_.jumps()));
    }
    if (elapsed() > o_.timeout_s)
      return fail(codes::kNotCentred,
                  fmt::format("E = {:.1f} px > delta {} px after {} s ({} jumps, v_f {:.1f} rad/s)",
                              std::abs(signed_error(p)), o_.delta_px, o_.timeout_s,
                              jump_controller_.jumps(), jump_controller_.v_f()));
    return Status::kRunning;
  }

  const Options o_;
  control::JumpCentringOptions jump_;
  control::PdCentringOptions pd_;
  control::JumpCentring jump_controller_;
  control::PdCentring pd_controller_;
  double marker_to_dock_px_ = 0;
  bool have_offset_ = false;
};

}  // namespace

const NodeDeclaration& center_node() { return declaration_of<Center>(); }

}  // namespace dock6d::skills::nodes
