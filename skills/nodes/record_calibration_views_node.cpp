// record_calibration_views: moves the arm through a pose set chosen for a
// well-conditioned chain calibration while its camera looks at a tag board
// lying on the table, and leaves the frames and the encoder readings at each
// pose on the blackboard (skills/nodes/calibration_views.hpp) for a solve
// (solve_calibration, app/calibration_nodes.hpp). Over the Robot interface
// only: encoders, joint commands, camera frames and the nominal chain and
// intrinsics; the board is found in the camera image, not read from the world.
#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "skills/docking/reach_path.hpp"
#include "skills/nodes/all_nodes.hpp"
#include "skills/nodes/calibration_views.hpp"
#include "skills/nodes/robot_action.hpp"
#include "skills/vision/tag_detector.hpp"

namespace dock6d::skills::nodes {
namespace {

using Pose = Eigen::Isometry3d;
using world::kinematics::ChainKinematics;
constexpr double kDeg = M_PI / 180;

// The board as the survey saw it: the detected tags' corners and the
// board's plane in the arm-base frame (nominal kinematics).
struct BoardSighting {
  std::vector<Eigen::Vector3d> corners;  // arm-base frame
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  // the board's normal, towards the camera
};

class RecordCalibrationViews final : public ArmAction {
 public:
  // What a mission sets (the meanings are in declaration()).
  struct Options : ArmOptions {
    int views = 20;
    int seed = 1;
    double tag_size_m = 0.04;
    int min_tags = 6;
    double range_rad = 0.5;
    int candidates = 3000;
    double max_tilt_deg = 40;
    double min_distance_m = 0.15;
    double max_distance_m = 0.6;
    double in_view_fraction = 0.8;
    double margin_px = 12;
    double clearance_m = 0.06;
    double min_spread_deg = 6;
    double settle_s = 2.0;
    double approach_rad = 0.03;
    bool approach_against_load = true;
    double average_s = 1.5;
    double speed_rad_s = 0.3;
    double stall_s = 4.0;
  };

  static Declaration<RecordCalibrationViews> declare() {
    using O = Options;
    return Declaration<RecordCalibrationViews>(
               "record_calibration_views",
               "Finds the tag board in view, then moves the arm through `views` poses that keep it "
               "in view with their camera rotations spread about two axes in the board's plane, "
               "and at each pose averages the encoders while the arm stands and takes a frame: the "
               "data of a chain calibration (solve_calibration)")
        .param("views", &O::views,
               "poses to record (besides the survey pose, which finds the board)", at_least(3))
        .param("seed", &O::seed, "seeds the random candidate poses", at_least(0))
        .param("tag_size_m", &O::tag_size_m, "the board's tags' black-border edge", above(0))
        .param("min_tags", &O::min_tags,
               "board tags a frame must show (fewer at the survey: FAILURE target_lost; at a "
               "pose: the view is dropped)",
               at_least(1))
        .param("range_rad", &O::range_rad,
               "candidate poses: each joint uniform within this of the survey pose", above(0))
        .param("candidates", &O::candidates, "random candidate poses drawn", at_least(1))
        .param("max_tilt_deg", &O::max_tilt_deg,
               "the optical axis at most this far from the board's normal", above(0))
        .param("min_distance_m", &O::min_distance_m, "board corners at least this far ahead",
               above(0))
        .param("max_distance_m", &O::max_distance_m, "... and at most this far", above(0))
        .param("in_view_fraction", &O::in_view_fraction,
               "share of the surveyed tag corners a pose must keep in the image", above(0))
        .param("margin_px", &O::margin_px, "... this far inside its border", at_least(0))
        .param("clearance_m", &O::clearance_m,
               "every joint, the end dock and the camera stay this far above the board's "
               "plane, at the poses and on the way",
               above(0))
        .param("min_spread_deg", &O::min_spread_deg,
               "the chosen poses' camera rotations must spread this much (standard "
               "deviation) about each of two axes in the board's plane, else FAILURE "
               "ik_unreachable",
               at_least(0))
        .param("settle_s", &O::settle_s,
               "wait this long at a pose before reading (the rig, turned by the move, comes "
               "to rest)",
               at_least(0))
        .param("approach_rad", &O::approach_rad,
               "reach every pose from this far away in every joint (below, or see "
               "approach_against_load), so that each joint's link rests on a side of its "
               "gear play the solve can tell",
               at_least(0))
        .param("approach_against_load", &O::approach_against_load,
               "reach each joint moving against its gravity load (the nominal chain's link "
               "masses) instead of from below: the motor lifts the link onto the flank the "
               "load then rests it on, so every joint's side of its play is its load's, "
               "however small the load")
        .param("average_s", &O::average_s,
               "average the encoders this long (every tick) while the arm stands", at_least(0))
        .param("speed_rad_s", &O::speed_rad_s, "joint speed (largest joint)", above(0))
        .param("stall_s", &O::stall_s, "fail with arm_stalled after this long without progress",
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
    result_.approach_side = o_.approach_rad > 0 ? -1 : 0;
    result_.approach_against_load = o_.approach_rad > 0 && o_.approach_against_load;
    vision::TagDetectorOptions d;
    d.tag_size_m = o_.tag_size_m;
    d.refine_photometric = false;  // it would use the very intrinsics being calibrated
    detector_ = std::make_unique<vision::TagDetector>(d, result_.camera);
    plan_.clear();
    next_ = 0;
    surveyed_ = false;
    begin_reading(robot.now());
    return Status::kRunning;
  }

  Status on_running() override {
    world::Robot& robot = ctx_.robot();
    const double now = robot.now();
    if (phase_ == Phase::kMoving) {
      const Status s = follow([this] {
        return fmt::format("no progress to calibration pose {} ({:.3f} rad off)", next_,
                           follower_.error_rad());
      });
      if (s != Status::kSuccess) return s;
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
    if (next_ >= plan_.size()) {
      context().log("info", *this,
                    fmt::format("recorded {} views; camera rotation spread {:.1f} and {:.1f} deg "
                                "about the board's in-plane axes",
                                result_.views.size(), result_.rotation_spread_min_deg,
                                result_.rotation_spread_max_deg));
      out_.set(result_);
      return Status::kSuccess;
    }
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

  // The pose set: random candidates about the survey pose that keep the
  // surveyed board in view, face it within max_tilt_deg and keep the arm
  // above it; of these, `views - 1` chosen one by one as the farthest (in
  // camera rotation) from those already chosen, so the rotations spread
  // about every axis; visited in nearest-neighbour order.
  Status plan(const Eigen::VectorXd& q0, const std::vector<vision::TagDetection>& tags) {
    const ChainKinematics& kin = kin_.get(ctx_.robot().chain());
    const Pose cam0 = kin.camera(q0);
    BoardSighting b;
    Eigen::Vector3d up_sum = Eigen::Vector3d::Zero();
    const double s = o_.tag_size_m / 2;
    for (const auto& t : tags) {
      const Pose tag = cam0 * t.tag_in_camera;
      for (const Eigen::Vector3d& c : {Eigen::Vector3d(-s, s, 0), Eigen::Vector3d(s, s, 0),
                                       Eigen::Vector3d(s, -s, 0), Eigen::Vector3d(-s, -s, 0)})
        b.corners.push_back(tag * c);
      b.point += tag.translation();
      up_sum -= tag.linear().col(2);  // tag z points into the board
    }
    b.point /= static_cast<double>(tags.size());
    b.up = up_sum.normalized();
    const world::CameraIntrinsics& k = result_.camera;
    std::vector<world::kinematics::FrameRef> refs;
    for (int j = 0; j < kin.dof(); ++j) refs.push_back(kin.joint_ref(j));
    refs.push_back(kin.end_dock_ref());
    refs.push_back(kin.camera_ref());
    const auto clear = [&](const Eigen::VectorXd& q) {
      for (const auto& r : refs)
        if ((kin.frame(q, r).translation() - b.point).dot(b.up) < o_.clearance_m) return false;
      return true;
    };
    const auto usable = [&](const Eigen::VectorXd& q) {
      if (!kin.within_limits(q) || !clear(q)) return false;
      const Pose cam = kin.camera(q);
      if (cam.linear().col(2).dot(-b.up) < std::cos(o_.max_tilt_deg * kDeg)) return false;
      const Pose inv = cam.inverse();
      int in = 0;
      for (const auto& c : b.corners) {
        const Eigen::Vector3d p = inv * c;
        if (p.z() < o_.min_distance_m || p.z() > o_.max_distance_m) continue;
        const double u = k.fx * p.x() / p.z() + k.cx, v = k.fy * p.y() / p.z() + k.cy;
        if (u >= o_.margin_px && v >= o_.margin_px && u <= k.width_px - 1 - o_.margin_px &&
            v <= k.height_px - 1 - o_.margin_px)
          ++in;
      }
      return in >= o_.in_view_fraction * static_cast<double>(b.corners.size());
    };
    // Camera rotation of q relative to the survey pose (rotation vector, arm-base frame).
    const auto rotation = [&](const Eigen::VectorXd& q) -> Eigen::Vector3d {
      const Eigen::AngleAxisd aa(kin.camera(q).linear() * cam0.linear().transpose());
      return aa.angle() * aa.axis();
    };
    std::mt19937_64 rng(static_cast<std::uint64_t>(o_.seed));
    std::uniform_real_distribution<double> u(-o_.range_rad, o_.range_rad);
    std::vector<Eigen::VectorXd> pool;
    std::vector<Eigen::Vector3d> pool_rot;
    for (int i = 0; i < o_.candidates; ++i) {
      Eigen::VectorXd q = q0;
      for (int j = 0; j < q.size(); ++j) q[j] += u(rng);
      if (!usable(q)) continue;
      pool.push_back(q);
      pool_rot.push_back(rotation(q));
    }
    // Farthest-point selection, starting from the survey pose.
    std::vector<Eigen::Vector3d> chosen_rot = {Eigen::Vector3d::Zero()};
    std::vector<Eigen::VectorXd> chosen;
    std::vector<double> nearest(pool.size(), std::numeric_limits<double>::infinity());
    while (static_cast<int>(chosen.size()) < o_.views) {
      std::size_t best = pool.size();
      double best_d = -1;
      for (std::size_t i = 0; i < pool.size(); ++i) {
        nearest[i] = std::min(nearest[i], (pool_rot[i] - chosen_rot.back()).norm());
        if (nearest[i] > best_d) {
          best_d = nearest[i];
          best = i;
        }
      }
      if (best == pool.size() || best_d <= 0) break;
      chosen.push_back(pool[best]);
      chosen_rot.push_back(pool_rot[best]);
      nearest[best] = 0;
    }
    if (static_cast<int>(chosen.size()) < o_.views)
      return fail(codes::kIkUnreachable,
                  fmt::format("only {} of {} candidate poses keep the board in view (needed {}): "
                              "widen range_rad or max_tilt_deg",
                              pool.size(), o_.candidates, o_.views));
    // The spread about the board's in-plane axes: the rotation vectors'
    // covariance, projected on the plane.
    Eigen::Vector3d e1 = b.up.unitOrthogonal(), e2 = b.up.cross(e1);
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    chosen_rot.erase(chosen_rot.begin());  // the survey pose is not a view
    for (const auto& r : chosen_rot) mean += Eigen::Vector2d(r.dot(e1), r.dot(e2));
    mean /= static_cast<double>(chosen_rot.size());
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (const auto& r : chosen_rot) {
      const Eigen::Vector2d d = Eigen::Vector2d(r.dot(e1), r.dot(e2)) - mean;
      cov += d * d.transpose();
    }
    cov /= static_cast<double>(chosen_rot.size());
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
    result_.rotation_spread_min_deg = std::sqrt(std::max(0.0, eig.eigenvalues()[0])) / kDeg;
    result_.rotation_spread_max_deg = std::sqrt(std::max(0.0, eig.eigenvalues()[1])) / kDeg;
    if (result_.rotation_spread_min_deg < o_.min_spread_deg)
      return fail(codes::kIkUnreachable,
                  fmt::format("the poses in reach spread the camera's rotation only {:.1f} deg "
                              "about one in-plane axis of the board (expected at least {:.1f}): "
                              "the solve would be ill-conditioned",
                              result_.rotation_spread_min_deg, o_.min_spread_deg));
    // Visit in nearest-neighbour order (joint space), each move a straight
    // joint line, or through the survey pose when the line would dip
    // towards the board.
    Eigen::VectorXd at = q0;
    std::vector<bool> done(chosen.size(), false);
    for (std::size_t n = 0; n < chosen.size(); ++n) {
      std::size_t best = 0;
      double best_d = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < chosen.size(); ++i)
        if (!done[i] && (chosen[i] - at).norm() < best_d) {
          best_d = (chosen[i] - at).norm();
          best = i;
        }
      done[best] = true;
      std::vector<Eigen::VectorXd> way;
      const Eigen::VectorXd start = approach_start(kin, chosen[best]);
      if (!joint_line(at, start, clear, way)) {
        way.clear();
        joint_line(at, q0, clear, way);
        joint_line(q0, start, clear, way);
      }
      if (o_.approach_rad > 0) joint_line(start, chosen[best], clear, way);
      plan_.push_back(std::move(way));
      at = chosen[best];
    }
    return Status::kRunning;
  }

  // Where the last straight move to pose q starts: approach_rad below q in
  // every joint, or, with approach_against_load, on the side of each joint
  // its gravity load pulls towards (the move then lifts the load: a
  // positive load torque pushes the link ahead of the motor, where the
  // motor moving down leaves it). The solve's sides (gear_play_sides)
  // follow the same rule on the same nominal chain.
  Eigen::VectorXd approach_start(const ChainKinematics& kin, const Eigen::VectorXd& q) const {
    Eigen::VectorXd side = Eigen::VectorXd::Constant(q.size(), -1.0);
    if (o_.approach_against_load) {
      const Eigen::VectorXd tau = docking::gravity_torques(kin, ctx_.robot().chain(), q);
      for (int j = 0; j < q.size(); ++j)
        if (tau[j] != 0) side[j] = tau[j] > 0 ? 1 : -1;
    }
    return q + o_.approach_rad * side;
  }

  // Appends the straight joint line from `from` (excluded) to `to`, a
  // waypoint every 0.05 rad of the largest joint; false if a waypoint is
  // not `clear`.
  template <class Clear>
  static bool joint_line(const Eigen::VectorXd& from, const Eigen::VectorXd& to, const Clear& clear,
                         std::vector<Eigen::VectorXd>& out) {
    const int n =
        std::max(2, static_cast<int>(std::ceil((to - from).cwiseAbs().maxCoeff() / 0.05)));
    bool ok = true;
    for (int i = 1; i <= n; ++i) {
      out.push_back(from + (to - from) * (static_cast<double>(i) / n));
      ok = ok && clear(out.back());
    }
    return ok;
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
  Eigen::VectorXd joint_sum_;
  int samples_ = 0;
  world::CameraFrame frame_;
};

}  // namespace

const NodeDeclaration& record_calibration_views_node() {
  return declaration_of<RecordCalibrationViews>();
}

}  // namespace dock6d::skills::nodes
