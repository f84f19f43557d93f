// record_calibration_views: moves the arm through a pose set chosen for a
// well-conditioned chain calibration while its camera looks at a tag board
// lying on the table, and leaves the frames and the encoder readings at each
// pose on the blackboard (skills/nodes/calibration_views.hpp) for a solve
// (solve_calibration, app/calibration_nodes.hpp). Over the Robot interface
// only: encoders, joint commands, camera frames and the nominal chain and
// intrinsics; the board is found in the camera image, not read from the world.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "skills/docking/calibration_poses.hpp"
#include "skills/nodes/all_nodes.hpp"
#include "skills/nodes/calibration_views.hpp"
#include "skills/nodes/robot_action.hpp"
#include "skills/vision/tag_detector.hpp"

namespace dock6d::skills::nodes {
namespace {

using Pose = Eigen::Isometry3d;

class RecordCalibrationViews final : public ArmAction {
 public:
  // What a mission sets (the meanings are in declaration()).
  struct Options : ArmOptions {
    docking::CalibrationPoseOptions poses;  // the pose set
    int min_tags = 6;
    double settle_s = 2.0;
    double average_s = 1.5;
    double speed_rad_s = 0.3;
    double stall_s = 4.0;
    double pose_timeout_s = 60;
  };

  static Declaration<RecordCalibrationViews> declare() {
    using O = Options;
    using P = docking::CalibrationPoseOptions;
    return Declaration<RecordCalibrationViews>(
               "record_calibration_views",
               "Finds the tag board in view, then moves the arm through `views` poses that keep it "
               "in view with their camera rotations spread about two axes in the board's plane, "
               "and at each pose averages the encoders while the arm stands and takes a frame: the "
               "data of a chain calibration (solve_calibration)")
        .param("views", member(&O::poses, &P::views),
               "poses to record (besides the survey pose, which finds the board)", at_least(3))
        .param("seed", member(&O::poses, &P::seed), "seeds the random candidate poses", at_least(0))
        .param("tag_size_m", member(&O::poses, &P::tag_size_m),
               "the board's tags' black-border edge", above(0))
        .param("min_tags", &O::min_tags,
               "board tags a frame must show (fewer at the survey: FAILURE target_lost; at a "
               "pose: the view is dropped)",
               at_least(1))
        .param("range_rad", member(&O::poses, &P::range_rad),
               "candidate poses: each joint uniform within this of the survey pose", above(0))
        .param("candidates", member(&O::poses, &P::candidates), "random candidate poses drawn",
               at_least(1))
        .param("max_tilt_deg", member(&O::poses, &P::max_tilt_deg),
               "the optical axis at most this far from the board's normal", above(0))
        .param("min_distance_m", member(&O::poses, &P::min_distance_m),
               "board corners at least this far ahead", above(0))
        .param("max_distance_m", member(&O::poses, &P::max_distance_m), "... and at most this far",
               above(0))
        .param("in_view_fraction", member(&O::poses, &P::in_view_fraction),
               "share of the surveyed tag corners a pose must keep in the image", above(0))
        .param("margin_px", member(&O::poses, &P::margin_px), "... this far inside its border",
               at_least(0))
        .param("clearance_m", member(&O::poses, &P::clearance_m),
               "every joint, the end dock and the camera stay this far above the board's "
               "plane, at the poses and on the way",
               above(0))
        .param("min_spread_deg", member(&O::poses, &P::min_spread_deg),
               "the chosen poses' camera rotations must spread this much (standard "
               "deviation) about each of two axes in the board's plane, else FAILURE "
               "ik_unreachable",
               at_least(0))
        .param("settle_s", &O::settle_s,
               "wait this long at a pose before reading (the rig, turned by the move, comes "
               "to rest)",
               at_least(0))
        .param("approach_rad", member(&O::poses, &P::approach_rad),
               "reach every pose from this far away in every joint (below, or see "
               "approach_against_load), so that each joint's link rests on a side of its "
               "gear play the solve can tell",
               at_least(0))
        .param("approach_against_load", member(&O::poses, &P::approach_against_load),
               "reach each joint moving against its gravity load (the nominal chain's link "
               "masses) instead of from below: the motor lifts the link onto the flank the "
               "load then rests it on, so every joint's side of its play is its load's, "
               "however small the load")
        .param("load_sign_margin_rad", member(&O::poses, &P::load_sign_margin_rad),
               "with approach_against_load, keep only poses at which every joint's gravity load "
               "keeps its sign (or stays below unloaded_torque_nm) with every joint this far off "
               "its reported angle (the build's zero offsets: the solve takes the sides of the "
               "gear play from the nominal chain at the reported angles)",
               at_least(0))
        .param("unloaded_torque_nm", member(&O::poses, &P::unloaded_torque_nm),
               "a joint load whose sign is not sure must stay below this (well below the bearing "
               "friction, so the link stays on the side the approach left it on)",
               at_least(0))
        .param("average_s", &O::average_s,
               "average the encoders this long (every tick) while the arm stands", at_least(0))
        .param("speed_rad_s", &O::speed_rad_s, "joint speed (largest joint)", above(0))
        .param("stall_s", &O::stall_s, "fail with arm_stalled after this long without progress",
               above(0))
        .param("pose_timeout_s", &O::pose_timeout_s,
               "a pose not reached and read this long after the move to it began drops its view",
               above(0))
        .param("balance_wheel", &O::balance_wheel, kBalanceWheelDoc)
        .output<CalibrationViews>("out", "the blackboard entry for the recorded views")
        .returns({codes::kTargetLost, codes::kIkUnreachable, codes::kArmStalled});
  }

  RecordCalibrationViews(exec::NodeArgs& a, SkillContext& ctx, const Options& o)
      : ArmAction(a, ctx, o.balance_wheel), o_(o), out_(a.output<CalibrationViews>("out")) {}

 private:
  enum class Phase { kMoving, kSettling, kReading };

  Status on_start() override {
    world::Robot& robot = ctx_.robot();
    result_ = CalibrationViews{};
    result_.camera = robot.camera_intrinsics();
    result_.chain_name = robot.chain().name;
    result_.dof = robot.chain().dof();
    const world::RigInfo rig = robot.rig();
    result_.has_pivot = rig.known();
    result_.pivot_point_m = rig.pivot_point;
    result_.pivot_axis = rig.pivot_axis;
    result_.approach_side = o_.poses.approach_rad > 0 ? -1 : 0;
    result_.approach_against_load = o_.poses.approach_rad > 0 && o_.poses.approach_against_load;
    vision::TagDetectorOptions d;
    d.tag_size_m = o_.poses.tag_size_m;
    d.refine_photometric = false;  // it would use the very intrinsics being calibrated
    detector_ = std::make_unique<vision::TagDetector>(d, result_.camera);
    plan_.clear();
    next_ = 0;
    surveyed_ = false;
    pose_deadline_s_ = std::numeric_limits<double>::infinity();
    begin_reading(robot.now());
    return Status::kRunning;
  }

  Status on_running() override {
    world::Robot& robot = ctx_.robot();
    const double now = robot.now();
    if (surveyed_ && now > pose_deadline_s_) {
      // Neither reached nor read in time (build seed 4 stood still at a pose
      // for 430 s, the cause not found): the view is dropped.
      follower_.hold(robot);
      context().log("warn", *this,
                    fmt::format("calibration pose {} not {} within {:.0f} s: view dropped", next_,
                                phase_ == Phase::kMoving ? "reached" : "read", o_.pose_timeout_s));
      return next_pose();
    }
    if (phase_ == Phase::kMoving) {
      switch (follower_.step(robot, now)) {
        case Move::kMoving:
          return Status::kRunning;
        case Move::kStalled:
          // A pose the arm as built does not reach (seen on build seed 1:
          // 0.02 rad short, the cause not found): its view is dropped, the
          // others still make the dataset (solve_calibration's min_views).
          follower_.hold(robot);
          context().log("warn", *this,
                        fmt::format("no progress to calibration pose {} ({:.3f} rad off): view "
                                    "dropped",
                                    next_, follower_.error_rad()));
          return next_pose();
        case Move::kArrived:
          break;
      }
      begin_reading(now);
      return Status::kRunning;
    }
    if (now < settled_at_s_) return Status::kRunning;
    phase_ = Phase::kReading;
    joint_sum_ += robot.joint_positions();
    ++samples_;
    if (frame_.image.empty()) {
      // The first frame exposed after the arm settled.
      if (auto f = robot.camera_frame(); f && f->stamp_s >= settled_at_s_) frame_ = std::move(*f);
    }
    if (now < settled_at_s_ + o_.average_s || frame_.image.empty()) return Status::kRunning;
    return take_view();
  }

  void on_halted() override { follower_.hold(ctx_.robot()); }

  void begin_reading(double now) {
    phase_ = Phase::kSettling;
    settled_at_s_ = now + o_.settle_s;
    joint_sum_ = Eigen::VectorXd::Zero(result_.dof);
    samples_ = 0;
    frame_ = world::CameraFrame{};
  }

  // The arm stood: keep the view, then plan (after the survey) or move on.
  Status take_view() {
    CalibrationView v;
    v.joints_rad = joint_sum_ / std::max(1, samples_);
    v.image = frame_.image;
    v.stamp_s = frame_.stamp_s;
    const std::vector<vision::TagDetection> tags = board_tags(v.image);
    v.board_tags = static_cast<int>(tags.size());
    if (!surveyed_) {
      surveyed_ = true;
      if (v.board_tags < o_.min_tags)
        return fail(codes::kTargetLost,
                    fmt::format("the calibration board is not in view: {} board tags found at the "
                                "survey pose, expected at least {}",
                                v.board_tags, o_.min_tags));
      // Not a view itself: the poses are all reached the same way (approach_rad).
      const Status planned = plan(v.joints_rad, tags);
      if (planned != Status::kRunning) return planned;
    } else if (v.board_tags >= o_.min_tags) {
      result_.views.push_back(std::move(v));
    } else {
      context().log(
          "warn", *this,
          fmt::format("pose {}: only {} board tags in view, view dropped", next_, v.board_tags));
    }
    return next_pose();
  }

  // Moves on to the next pose of the plan, or ends with the views recorded.
  Status next_pose() {
    if (next_ >= plan_.size()) {
      context().log("info", *this,
                    fmt::format("recorded {} views; camera rotation spread {:.1f} and {:.1f} deg "
                                "about the board's in-plane axes",
                                result_.views.size(), result_.rotation_spread_min_deg,
                                result_.rotation_spread_max_deg));
      out_.set(result_);
      return Status::kSuccess;
    }
    pose_deadline_s_ = ctx_.robot().now() + o_.pose_timeout_s;
    follower_.start(
        plan_[next_++],
        {.speed_rad_s = o_.speed_rad_s, .position_tol_rad = 0.008, .stall_s = o_.stall_s},
        ctx_.robot().now());
    phase_ = Phase::kMoving;
    return Status::kRunning;
  }

  // The board's tags in a frame (every tag36h11 tag but the target's).
  std::vector<vision::TagDetection> board_tags(const cv::Mat& image) {
    std::vector<vision::TagDetection> out;
    for (auto& t : detector_->detect_all(image)) {
      if (t.id == ctx_.target().tag_id) continue;
      if (!out.empty() && out.back().id == t.id) continue;  // a tag's best detection first
      out.push_back(std::move(t));
    }
    return out;
  }

  // The pose set (skills/docking/calibration_poses.hpp) from the survey.
  Status plan(const Eigen::VectorXd& q0, const std::vector<vision::TagDetection>& tags) {
    std::vector<Pose> tags_in_camera;
    for (const auto& t : tags) tags_in_camera.push_back(t.tag_in_camera);
    docking::CalibrationPosePlan p =
        docking::plan_calibration_poses(kin_.get(ctx_.robot().chain()), ctx_.robot().chain(),
                                        result_.camera, q0, tags_in_camera, o_.poses);
    result_.rotation_spread_min_deg = p.rotation_spread_min_deg;
    result_.rotation_spread_max_deg = p.rotation_spread_max_deg;
    if (!p.error.empty()) return fail(codes::kIkUnreachable, p.error);
    for (auto& way : p.ways) plan_.push_back(std::move(way));
    return Status::kRunning;
  }

  const Options o_;
  exec::Output<CalibrationViews> out_;
  std::unique_ptr<vision::TagDetector> detector_;
  CalibrationViews result_;
  std::vector<std::vector<Eigen::VectorXd>> plan_;
  std::size_t next_ = 0;
  bool surveyed_ = false;
  Phase phase_ = Phase::kSettling;
  double settled_at_s_ = 0;
  double pose_deadline_s_ = std::numeric_limits<double>::infinity();
  Eigen::VectorXd joint_sum_;
  int samples_ = 0;
  world::CameraFrame frame_;
};

}  // namespace

const NodeDeclaration& record_calibration_views_node() {
  return declaration_of<RecordCalibrationViews>();
}

}  // namespace dock6d::skills::nodes
