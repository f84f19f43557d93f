// target_in_view: Algorithm 1 lines 16-18 as a condition. Where the marker
// should appear given the located target and the arm's joints: if the rig
// has not drifted, the observed blob is there.
#include <fmt/format.h>

#include <cmath>

#include "skills/nodes/all_nodes.hpp"
#include "skills/nodes/blackboard_types.hpp"
#include "skills/nodes/robot_action.hpp"

namespace dock6d::skills::nodes {
namespace {

class TargetInView final : public exec::ConditionNode {
 public:
  // What a mission sets (the meanings are in declaration()).
  struct Options {
    double delta_px = 30;
    bool require_tag = false;
    int grace_frames = 2;
  };

  // The node type: its parameters, with Options{} as their defaults, their
  // ranges and meanings.
  static Declaration<TargetInView> declare() {
    using O = Options;
    return Declaration<TargetInView>(
               "target_in_view",
               "Algorithm 1 lines 16-18: the marker is where the located target says it should be "
               "(the rig has not drifted); fails with check_failed otherwise")
        .input<Pose>("target", "the located target dock (arm-base frame)")
        .param("delta_px", &O::delta_px, "largest drift of the marker in image x", above(0))
        .param("require_tag", &O::require_tag, "also require the tag to be detected")
        .param("grace_frames", &O::grace_frames,
               "frames in a row that may fail before the condition does", at_least(0));
  }

  TargetInView(exec::NodeArgs& a, SkillContext& ctx, const Options& o)
      : ConditionNode(a), ctx_(ctx), o_(o), target_(a.input<Pose>("target")) {}

 private:
  bool check() override {
    Perception& p = ctx_.perception();
    p.poll();
    if (p.frame_sequence() == last_sequence_)
      return verdict_;  // no new frame: keep the last answer
    last_sequence_ = p.frame_sequence();
    world::Robot& robot = ctx_.robot();
    const Pose camera_in_base = kin_.get(robot.chain()).camera(robot.joint_positions());
    const Eigen::Vector3d marker_in_base = target_.get() * ctx_.target().marker_in_dock;
    const Eigen::Vector3d m = camera_in_base.inverse() * marker_in_base;
    const world::CameraIntrinsics& k = p.intrinsics();
    bool ok = true;
    if (m.z() > 0.01) {
      const double u = k.fx * m.x() / m.z() + k.cx;
      const double v = k.fy * m.y() / m.z() + k.cy;
      const bool expect_visible = u > 10 && u < k.width_px - 10 && v > 10 && v < k.height_px - 10;
      if (expect_visible) {
        if (!p.blob().seen) {
          ok = false;
          why_ = "the marker should be in view but is not seen";
        } else {
          const double drift = std::abs(p.blob().centroid_px.x - u);
          ctx_.last_blob_error_px = drift;
          if (drift > o_.delta_px) {
            ok = false;
            why_ = fmt::format(
                "the marker is {:.1f} px from where it should be (> {} px): the rig drifted", drift,
                o_.delta_px);
          }
        }
        if (ok && o_.require_tag && !p.tag()) {
          ok = false;
          why_ = "the tag is not seen: " + p.tag_why_not();
        }
      }
    }
    misses_ = ok ? 0 : misses_ + 1;
    verdict_ = misses_ <= o_.grace_frames;
    return verdict_;
  }
  std::string why_not() const override { return why_; }

  SkillContext& ctx_;
  const Options o_;
  exec::Input<Pose> target_;
  int misses_ = 0;
  bool verdict_ = true;
  std::uint64_t last_sequence_ = 0;
  std::string why_;
  KinematicsCache kin_;
};

}  // namespace

const NodeDeclaration& target_in_view_node() { return declaration_of<TargetInView>(); }

}  // namespace dock6d::skills::nodes
