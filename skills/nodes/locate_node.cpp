// locate: the target dock's pose in the arm-base frame from several tag
// sightings (skills/locate/locate.hpp: tag pose x camera calibration x
// forward kinematics, robust mean), over the Robot interface: encoders,
// camera and, to bring a cut-off tag into view, joint commands.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "skills/docking/dock_path.hpp"
#include "skills/locate/locate.hpp"
#include "skills/nodes/all_nodes.hpp"
#include "skills/nodes/blackboard_types.hpp"
#include "skills/nodes/robot_action.hpp"
#include "skills/vision/tag_aspect.hpp"

namespace dock6d::skills::nodes {
namespace {

// What a mission sets (the meanings are in Locate::declare()).
struct LocateOptions : ArmOptions {
  int samples = 6;
  double settle_s = 0.3;
  double timeout_s = 8;
  bool fit_aspect = true;
  double reframe_after_s = 2.0;
  double step_back_m = 0.04;
  int max_steps = 3;
  double step_speed_rad_s = 0.2;
};

// When the marker is in view but no tag is seen for reframe_after_s (the
// tag's far edge cut off at the image border, or behind the arm's own end
// module: C-1 near, jittered seed 20001), the camera steps back along its
// optical axis, which draws everything in view towards the image centre,
// and the sighting starts over from there. Each step is step_back_m longer
// than the one before, over the node's life: a retry after target_lost
// looks from farther back than the attempt that failed.
class Locate final : public ArmNode<LocateOptions> {
 public:
  // The node type: its parameters, with Options{} as their defaults, their
  // ranges and meanings.
  static Declaration<Locate> declare() {
    return Declaration<Locate>(
               "locate",
               "Target dock pose in the arm-base frame: tag pose x camera calibration "
               "x forward kinematics, robust mean of several sightings")
        .output<Pose>("out", "the target dock pose (arm-base frame)")
        .param("samples", &LocateOptions::samples, "tag sightings averaged", at_least(1))
        .param("settle_s", &LocateOptions::settle_s,
               "wait this long with the arm held before the first sighting", at_least(0))
        .param("timeout_s", &LocateOptions::timeout_s, "fail with target_lost after this long",
               above(0))
        .param("fit_aspect", &LocateOptions::fit_aspect,
               "fit the camera's pixel aspect (fx / fy) to the sightings' tag corners and "
               "locate with it (a 1 % aspect error tilts an oblique tag's pose by 2 deg; "
               "skills/vision/tag_aspect.hpp)")
        .param("reframe_after_s", &LocateOptions::reframe_after_s,
               "the marker in view but no tag seen this long: the camera steps back along its "
               "optical axis and looks again (0: never)",
               at_least(0))
        .param("step_back_m", &LocateOptions::step_back_m,
               "the first step back; each later one (a retry after target_lost too) is this "
               "much longer",
               above(0))
        .param("max_steps", &LocateOptions::max_steps, "steps back in the node's life at most",
               at_least(0))
        .param("step_speed_rad_s", &LocateOptions::step_speed_rad_s, "joint speed of a step back",
               above(0))
        .param("balance_wheel", &LocateOptions::balance_wheel, kBalanceWheelDoc)
        .returns({codes::kTargetLost});
  }

  Locate(exec::NodeArgs& a, SkillContext& ctx, const Options& o)
      : ArmNode(a, ctx, o), out_(a.output<Pose>("out")) {}

 private:
  Status start() override {
    sightings_.clear();
    control::hold_here(ctx_.robot());
    last_sequence_ = ctx_.perception().frame_sequence();
    look_start_s_ = ctx_.robot().now();
    stepped_ = moving_ = false;
    return Status::kRunning;
  }
  void on_halted() override {
    if (moving_) follower_.hold(ctx_.robot());
    moving_ = false;
  }
  // A step back of the camera along its optical axis (the end dock's
  // Cartesian line), or false when the arm cannot make it.
  bool start_step_back(double distance_m) {
    world::Robot& robot = ctx_.robot();
    const world::kinematics::ChainKinematics& kin = kin_.get(robot.chain());
    Eigen::VectorXd q = robot.joint_positions();
    const Pose from = kin.end_dock(q);
    const Pose& cam_in_dock = robot.chain().camera_in_end_dock;
    const Pose camera_to = kin.camera(q) * Eigen::Translation3d(0, 0, -distance_m);
    const Pose to = camera_to * cam_in_dock.inverse();
    auto tracker = docking::make_tracking_solver(kin);
    std::vector<Eigen::VectorXd> waypoints;
    std::string why;
    const int steps = std::max(4, static_cast<int>(std::ceil(distance_m / 0.005)));
    if (!docking::cartesian_segment(*tracker, from, to, steps, q, waypoints, 0.003, 2 * M_PI / 180,
                                    0.3, &why)) {
      context().log("info", *this, "no step back of the camera: " + why);
      return false;
    }
    follower_.start(std::move(waypoints),
                    {.speed_rad_s = o_.step_speed_rad_s, .position_tol_rad = 0.008}, robot.now());
    return true;
  }
  Status running() override {
    Perception& p = ctx_.perception();
    world::Robot& robot = ctx_.robot();
    if (moving_) {
      const Status s = follow([this] {
        return fmt::format("the camera's step back stalled ({:.3f} rad off, joint {})",
                           follower_.error_rad(), follower_.worst_joint());
      });
      if (s != Status::kSuccess) return s;
      moving_ = false;
      control::hold_here(robot);
      look_start_s_ = robot.now();
      last_sequence_ = p.frame_sequence();
      return Status::kRunning;
    }
    const double looking_s = robot.now() - look_start_s_;
    if (looking_s > o_.timeout_s) {
      return fail(codes::kTargetLost,
                  fmt::format("{} of {} tag sightings in {} s (last: {}{})", sightings_.size(),
                              o_.samples, o_.timeout_s, p.tag_why_not(),
                              stepped_ ? ", after the camera stepped back" : ""));
    }
    // The marker is there, the tag is not (wholly) seen: step back, once an
    // attempt, farther each time.
    if (!stepped_ && sightings_.empty() && o_.reframe_after_s > 0 &&
        looking_s > o_.reframe_after_s && steps_ < o_.max_steps && p.blob().seen) {
      stepped_ = true;
      ++steps_;
      const double d = o_.step_back_m * steps_;
      if (start_step_back(d)) {
        context().log("info", *this,
                      fmt::format("marker in view, no tag for {:.1f} s ({}): the camera steps "
                                  "back {:.0f} mm",
                                  looking_s, p.tag_why_not(), d * 1000));
        moving_ = true;
        return Status::kRunning;
      }
    }
    if (p.frame_sequence() == last_sequence_ || looking_s < o_.settle_s) return Status::kRunning;
    last_sequence_ = p.frame_sequence();
    const auto& tag = p.tag();
    if (!tag) return Status::kRunning;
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

  exec::Output<Pose> out_;
  std::vector<Sighting> sightings_;
  std::uint64_t last_sequence_ = 0;
  double look_start_s_ = 0;  // since when the camera has been still, looking
  bool stepped_ = false;     // this attempt stepped back (or could not)
  bool moving_ = false;      // stepping back now
  int steps_ = 0;            // steps back in the node's life (across retries)
};

}  // namespace

const NodeDeclaration& locate_node() { return declaration_of<Locate>(); }

}  // namespace dock6d::skills::nodes
