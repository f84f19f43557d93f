// locate: the target dock's pose in the arm-base frame from several tag
// sightings (skills/locate/locate.hpp: tag pose x camera calibration x
// forward kinematics, robust mean), over the Robot interface: encoders,
// camera and, to bring a cut-off or hidden tag into view, joint commands.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "skills/docking/dock_path.hpp"
#include "skills/locate/locate.hpp"
#include "skills/locate/view_choice.hpp"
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
  double turn_deg = 12;
  int max_steps = 3;
  double step_speed_rad_s = 0.2;
  double same_view_m = 0.015;
};

// When the marker is in view but no tag is seen for reframe_after_s (the
// tag's far edge cut off at the image border, or behind the arm's own end
// module: C-1 near, jittered seed 20001), the camera moves to another view
// and the sighting starts over from there (skills/locate/view_choice.hpp):
// candidates step back along the optical axis and turn about the marker
// (aimed at it, turned about the camera's x and y), each solved by IK, and
// the one nearest in joint space is taken of those from which every guess
// of the tag (the marker's distance from its blob, the target's yaw
// unknown) is predicted wholly in the image and clear of the arm's links
// (skills/locate/self_occlusion.hpp). A view the tag was not seen from is
// remembered over the node's life and never chosen again: a retry after
// target_lost that starts where the failed attempt looked moves at once to
// a view it has not tried. No usable view: no_clear_view.
class Locate final : public ArmNode<LocateOptions> {
 public:
  // The node type: its parameters, with Options{} as their defaults, their
  // ranges and meanings.
  static Declaration<Locate> declare() {
    using O = LocateOptions;
    return Declaration<Locate>(
               "locate",
               "Target dock pose in the arm-base frame: tag pose x camera calibration "
               "x forward kinematics, robust mean of several sightings")
        .output<Pose>("out", "the target dock pose (arm-base frame)")
        .param("samples", &O::samples, "tag sightings averaged", at_least(1))
        .param("settle_s", &O::settle_s,
               "wait this long with the arm held before the first sighting", at_least(0))
        .param("timeout_s", &O::timeout_s,
               "fail with target_lost after looking this long from one view", above(0))
        .param("fit_aspect", &O::fit_aspect,
               "fit the camera's pixel aspect (fx / fy) to the sightings' tag corners and "
               "locate with it (a 1 % aspect error tilts an oblique tag's pose by 2 deg; "
               "skills/vision/tag_aspect.hpp)")
        .param("reframe_after_s", &O::reframe_after_s,
               "the marker in view but no tag seen this long: the camera moves to a view from "
               "which the tag is predicted wholly in the image and clear of the arm's own "
               "links, and looks again (0: never)",
               at_least(0))
        .param("step_back_m", &O::step_back_m,
               "candidate views step back along the optical axis by 0 to 3 times this", above(0))
        .param("turn_deg", &O::turn_deg,
               "candidate views aimed at the marker also turn about it by this much, about "
               "the camera's x and y axes (0: aimed only)",
               at_least(0))
        .param("max_steps", &O::max_steps, "view changes in the node's life at most", at_least(0))
        .param("step_speed_rad_s", &O::step_speed_rad_s, "joint speed of a view change", above(0))
        .param("same_view_m", &O::same_view_m,
               "a candidate camera this near (and turned under 5 deg from) a view the tag "
               "was not seen from is that view, and not chosen again",
               above(0))
        .param("balance_wheel", &O::balance_wheel, kBalanceWheelDoc)
        .returns({codes::kTargetLost, codes::kNoClearView});
  }

  Locate(exec::NodeArgs& a, SkillContext& ctx, const Options& o)
      : ArmNode(a, ctx, o), out_(a.output<Pose>("out")) {}

 private:
  Status start() override {
    sightings_.clear();
    control::hold_here(ctx_.robot());
    last_sequence_ = ctx_.perception().frame_sequence();
    look_start_s_ = ctx_.robot().now();
    moving_ = false;
    // A retry that starts where a failed look was made moves on at once.
    // (The joints are read only then: on a noisy robot every reading draws
    // from the encoders' noise stream, and a run without a failed look
    // stays the run it was.)
    at_failed_view_ = false;
    if (!failed_views_.empty()) {
      const Pose camera = camera_now();
      at_failed_view_ = std::any_of(failed_views_.begin(), failed_views_.end(), [&](const Pose& f) {
        return locate::same_view(camera, f, view_options());
      });
    }
    return Status::kRunning;
  }
  void on_halted() override {
    if (moving_) follower_.hold(ctx_.robot());
    moving_ = false;
  }
  Pose camera_now() {
    world::Robot& robot = ctx_.robot();
    return kin_.get(robot.chain()).camera(robot.joint_positions());
  }
  locate::ViewChoiceOptions view_options() const {
    locate::ViewChoiceOptions vo;
    vo.same_view_m = o_.same_view_m;
    return vo;
  }
  // The tag was not seen from here: remember the view (once).
  void remember_failed_view() {
    const Pose camera = camera_now();
    if (std::none_of(failed_views_.begin(), failed_views_.end(),
                     [&](const Pose& f) { return locate::same_view(camera, f, view_options()); }))
      failed_views_.push_back(camera);
  }
  // Chooses a view predicted to show the whole tag clear of the arm's links
  // and starts the move there; false (with the reason) when there is none.
  bool start_view_change(const vision::BlobObservation& blob, std::string* why, std::string* what) {
    world::Robot& robot = ctx_.robot();
    const world::model::Chain& chain = robot.chain();
    const world::kinematics::ChainKinematics& kin = kin_.get(chain);
    const Eigen::VectorXd q = robot.joint_positions();
    const Pose camera = kin.camera(q);
    const world::CameraIntrinsics& k = ctx_.perception().intrinsics();
    const Eigen::Vector3d up = robot.rig().pivot_axis.normalized();
    const TargetModuleInfo& t = ctx_.target();
    const locate::MarkerSheet sheet{t.marker_size_m, t.marker_in_dock, t.dock_in_tag};
    const Eigen::Vector2d centroid(blob.centroid_px.x, blob.centroid_px.y);
    bool ok = false;
    const Eigen::Vector3d marker =
        locate::marker_point_from_blob(camera, k, centroid, blob.area_px, t.marker_size_m, up, &ok);
    const std::vector<Pose> guesses =
        locate::tag_guesses_from_marker(camera, k, centroid, blob.area_px, sheet, up);
    if (!ok || guesses.empty()) {
      *why = "the marker's blob gives no guess of the tag (not on a face turned to the camera)";
      return false;
    }
    locate::ViewCandidateOptions co;
    co.back_m = {0, o_.step_back_m, 2 * o_.step_back_m, 3 * o_.step_back_m};
    const double turn = o_.turn_deg * M_PI / 180;
    co.turn_rad = turn > 0 ? std::vector<double>{0, -turn, turn} : std::vector<double>{0};
    const std::vector<locate::ViewCandidate> candidates =
        locate::view_candidates(camera, marker, co);
    const locate::ArmView arm{kin, chain, q, k, t.tag_size_m, up, marker};
    auto tracker = docking::make_tracking_solver(kin);
    const locate::ViewChoiceOptions vo = view_options();
    const locate::ViewChoice choice =
        locate::choose_view(arm, guesses, candidates, failed_views_, *tracker, vo);
    const locate::TagViewPrediction here = locate::worst_prediction(arm, q, guesses, vo.view);
    const std::string from_here = fmt::format(
        "from here the tag (as guessed) is up to {:.0f} % out of the image and {:.0f} % behind "
        "the arm{}",
        here.outside_fraction * 100, here.covered_fraction * 100,
        here.covering_module >= 0
            ? fmt::format(" (module {} link {})", here.covering_module, here.covering_link)
            : "");
    if (!choice.ok()) {
      *why = choice.summary() + "; " + from_here;
      return false;
    }
    // The nearest usable view that a Cartesian line of the end dock reaches.
    const Pose& cam_in_dock = chain.camera_in_end_dock;
    for (const locate::ChosenView& v : choice.usable) {
      Eigen::VectorXd qs = q;
      std::vector<Eigen::VectorXd> waypoints;
      std::string no_line;
      const Pose to = v.camera * cam_in_dock.inverse();
      const double distance_m = (v.camera.translation() - camera.translation()).norm();
      const double angle_rad =
          Eigen::AngleAxisd(camera.linear().transpose() * v.camera.linear()).angle();
      const int steps =
          std::max(4, static_cast<int>(std::ceil(std::max(distance_m / 0.005, angle_rad / 0.02))));
      auto line_tracker = docking::make_tracking_solver(kin);
      if (!docking::cartesian_segment(*line_tracker, kin.end_dock(q), to, steps, qs, waypoints,
                                      0.003, 2 * M_PI / 180, 0.3, &no_line))
        continue;
      follower_.start(std::move(waypoints),
                      {.speed_rad_s = o_.step_speed_rad_s, .position_tol_rad = 0.008}, robot.now());
      *what = fmt::format("{} ({:.2f} rad of joints; of {}); {}",
                          candidates[static_cast<std::size_t>(v.index)].describe(),
                          v.joint_distance_rad, choice.summary(), from_here);
      return true;
    }
    *why = choice.summary() + ", none on a line the end dock can follow; " + from_here;
    return false;
  }
  Status running() override {
    Perception& p = ctx_.perception();
    world::Robot& robot = ctx_.robot();
    if (moving_) {
      const Status s = follow([this] {
        return fmt::format("the camera's move to another view stalled ({:.3f} rad off, joint {})",
                           follower_.error_rad(), follower_.worst_joint());
      });
      if (s != Status::kSuccess) return s;
      moving_ = false;
      at_failed_view_ = false;
      control::hold_here(robot);
      look_start_s_ = robot.now();
      last_sequence_ = p.frame_sequence();
      return Status::kRunning;
    }
    const double looking_s = robot.now() - look_start_s_;
    if (looking_s > o_.timeout_s) {
      remember_failed_view();
      return fail(codes::kTargetLost,
                  fmt::format("{} of {} tag sightings in {} s (last: {}{})", sightings_.size(),
                              o_.samples, o_.timeout_s, p.tag_why_not(),
                              steps_ > 0 ? fmt::format(", after {} view change{}", steps_,
                                                       steps_ > 1 ? "s" : "")
                                         : ""));
    }
    // The marker is there, the tag is not (wholly) seen, or this is the view
    // a failed attempt looked from: move to another view.
    const bool unseen = o_.reframe_after_s > 0 && looking_s > o_.reframe_after_s;
    const bool retry_here = o_.reframe_after_s > 0 && at_failed_view_ && looking_s >= o_.settle_s;
    if (sightings_.empty() && (unseen || retry_here) && steps_ < o_.max_steps && p.blob().seen) {
      remember_failed_view();
      at_failed_view_ = false;
      ++steps_;
      std::string why, what;
      if (!start_view_change(p.blob(), &why, &what))
        return fail(codes::kNoClearView, "no view shows the whole tag clear of the arm: " + why);
      context().log("info", *this,
                    retry_here
                        ? fmt::format("the view of a failed look: the camera moves to {}", what)
                        : fmt::format("marker in view, no tag for {:.1f} s ({}): the "
                                      "camera moves to {}",
                                      looking_s, p.tag_why_not(), what));
      moving_ = true;
      return Status::kRunning;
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
  double look_start_s_ = 0;         // since when the camera has been still, looking
  bool moving_ = false;             // moving to another view now
  bool at_failed_view_ = false;     // this attempt started where a failed look was made
  int steps_ = 0;                   // view changes in the node's life (across retries)
  std::vector<Pose> failed_views_;  // cameras (arm-base frame) the tag was not seen from
};

}  // namespace

const NodeDeclaration& locate_node() { return declaration_of<Locate>(); }

}  // namespace dock6d::skills::nodes
