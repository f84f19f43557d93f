// locate: the target dock's pose in the arm-base frame from several tag
// sightings (skills/locate/locate.hpp: tag pose x camera calibration x
// forward kinematics, robust mean), over the Robot interface: encoders and
// camera.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "skills/locate/locate.hpp"
#include "skills/nodes/all_nodes.hpp"
#include "skills/nodes/blackboard_types.hpp"
#include "skills/nodes/robot_action.hpp"
#include "skills/vision/tag_aspect.hpp"

namespace dock6d::skills::nodes {
namespace {

using exec::Status;

class Locate final : public RobotAction {
 public:
  // What a mission sets (the meanings are in declaration()).
  struct Options {
    int samples = 6;
    double settle_s = 0.3;
    double timeout_s = 8;
    bool fit_aspect = true;
  };

  // The node type: its parameters, with Options{} as their defaults, their
  // ranges and meanings.
  static const Declaration<Locate>& declaration() {
    using O = Options;
    static const auto d =
        Declaration<Locate>("locate", exec::NodeKind::kAction,
                            "Target dock pose in the arm-base frame: tag pose x camera calibration "
                            "x forward kinematics, robust mean of several sightings")
            .output<Pose>("out", "the target dock pose (arm-base frame)")
            .param("samples", &O::samples, "tag sightings averaged", at_least(1))
            .param("settle_s", &O::settle_s,
                   "wait this long with the arm held before the first sighting", at_least(0))
            .param("timeout_s", &O::timeout_s, "fail with target_lost after this long", above(0))
            .param("fit_aspect", &O::fit_aspect,
                   "fit the camera's pixel aspect (fx / fy) to the sightings' tag corners and "
                   "locate with it (a 1 % aspect error tilts an oblique tag's pose by 2 deg; "
                   "skills/vision/tag_aspect.hpp)")
            .returns({codes::kTargetLost});
    return d;
  }

  Locate(exec::NodeArgs& a, SkillContext& ctx, const Options& o)
      : RobotAction(a, ctx), o_(o), out_(a.output<Pose>("out")) {}

 private:
  Status on_start() override {
    reset_tick();
    begin_tick();
    sightings_.clear();
    control::hold_here(ctx_.robot());
    last_sequence_ = ctx_.perception().frame_sequence();
    return Status::kRunning;
  }
  Status on_running() override {
    begin_tick();
    Perception& p = ctx_.perception();
    if (elapsed() > o_.timeout_s) {
      return fail(codes::kTargetLost,
                  fmt::format("{} of {} tag sightings in {} s (last: {})", sightings_.size(),
                              o_.samples, o_.timeout_s, p.tag_why_not()));
    }
    if (p.frame_sequence() == last_sequence_ || elapsed() < o_.settle_s) return Status::kRunning;
    last_sequence_ = p.frame_sequence();
    const auto& tag = p.tag();
    if (!tag) return Status::kRunning;
    world::Robot& robot = ctx_.robot();
    Sighting sighting{tag->undistorted_corners_px, tag->tag_in_camera, robot.joint_positions(), 0};
    if (o_.fit_aspect) {
      const vision::TagAspectFit f = vision::fit_tag_pose(
          sighting.corners, p.intrinsics(), ctx_.target().tag_size_m, sighting.tag_in_camera);
      sighting.x_scale = f.ok && std::abs(f.x_scale - 1) <= kMaxAspectError ? f.x_scale : 0;
    }
    sightings_.push_back(std::move(sighting));
    if (static_cast<int>(sightings_.size()) < o_.samples) return Status::kRunning;
    // The pixel aspect is the camera's: the median of the sightings' fits,
    // then every pose again with it held (a single frame's fit is noisier).
    double x_scale = 1;
    if (o_.fit_aspect) {
      std::vector<double> scales;
      for (const Sighting& s : sightings_)
        if (s.x_scale > 0) scales.push_back(s.x_scale);
      if (2 * scales.size() > sightings_.size()) {
        std::nth_element(scales.begin(),
                         scales.begin() + static_cast<std::ptrdiff_t>(scales.size() / 2),
                         scales.end());
        x_scale = scales[scales.size() / 2];
      }
    }
    const world::kinematics::ChainKinematics& kin = kin_.get(robot.chain());
    std::vector<Pose> poses;
    for (const Sighting& s : sightings_) {
      Pose tag_in_camera = s.tag_in_camera;
      if (x_scale != 1) {
        const vision::TagAspectFit f = vision::fit_tag_pose(
            s.corners, p.intrinsics(), ctx_.target().tag_size_m, s.tag_in_camera, x_scale);
        if (f.ok) tag_in_camera = f.tag_in_camera;
      }
      poses.push_back(locate::target_dock_in_base(kin, s.q, robot.chain().camera_in_end_dock,
                                                  tag_in_camera, ctx_.target().dock_in_tag));
    }
    const locate::PoseAverage mean = locate::robust_mean(poses);
    if (!mean.ok) {
      sightings_.erase(sightings_.begin());  // keep the newest; wait for a consensus
      return Status::kRunning;
    }
    out_.set(mean.mean);

    context().log(
        "info", *this,
        fmt::format("target dock {} ({} of {} samples, rms {:.2f} mm{})", format_pose(mean.mean),
                    mean.inliers, mean.samples, mean.position_rms_m * 1000,
                    o_.fit_aspect ? fmt::format(", pixel aspect x {:.4f}", x_scale) : ""));
    return Status::kSuccess;
  }

  // A tag seen: its corners, the detector's pose, the joints at the frame,
  // and the pixel aspect its corners alone fit (0: no fit).
  struct Sighting {
    std::array<cv::Point2d, 4> corners;
    Pose tag_in_camera;
    Eigen::VectorXd q;
    double x_scale;
  };
  // A fitted aspect further than this from 1 is a bad fit, not the camera.
  static constexpr double kMaxAspectError = 0.05;

  const Options o_;
  exec::Output<Pose> out_;
  std::vector<Sighting> sightings_;
  std::uint64_t last_sequence_ = 0;
  KinematicsCache kin_;
};

}  // namespace

const NodeDeclaration& locate_node() { return Locate::declaration(); }

}  // namespace dock6d::skills::nodes
