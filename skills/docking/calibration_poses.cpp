// The pose set of a chain calibration (skills/nodes/record_calibration_views):
// the arm's poses about a survey pose from which its camera sees a tag
// board, chosen for a well-conditioned solve, and the joint paths through
// them. An algorithm over the nominal chain and intrinsics only.
#include "skills/docking/calibration_poses.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "skills/docking/reach_path.hpp"

namespace dock6d::skills::docking {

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

CalibrationPosePlan failed(CalibrationPosePlan& plan, std::string why) {
  plan.error = std::move(why);
  plan.ways.clear();
  return plan;
}

// Where the last straight move to pose q starts: approach_rad below q in
// every joint, or, with approach_against_load, on the side of each joint
// its gravity load pulls towards (the move then lifts the load: a
// positive load torque pushes the link ahead of the motor, where the
// motor moving down leaves it). The solve's sides (gear_play_sides)
// follow the same rule on the same nominal chain.
Eigen::VectorXd approach_start(const ChainKinematics& kin, const world::model::Chain& chain,
                               const Eigen::VectorXd& q, const CalibrationPoseOptions& o) {
  Eigen::VectorXd side = Eigen::VectorXd::Constant(q.size(), -1.0);
  if (o.approach_against_load) {
    const Eigen::VectorXd tau = gravity_torques(kin, chain, q);
    for (int j = 0; j < q.size(); ++j)
      if (tau[j] != 0) side[j] = tau[j] > 0 ? 1 : -1;
  }
  return q + o.approach_rad * side;
}

// True if every joint's side of its gear play is what the solve will take
// it to be (the sign of its load on the nominal chain at q) on the robot
// as built: the load keeps its sign with the joints up to
// load_sign_margin_rad off q (to first order, each joint's sensitivity
// summed), or is too small to move the link off the flank the approach
// left it on. A load near zero whose sign a build error can turn would
// leave the link on either flank: a 0.48 deg error of that joint in that
// view (a roll joint at 0.001 N m nominal, 0.012 N m as built, seen in the
// sim on build seed 6).
bool load_sides_sure(const ChainKinematics& kin, const world::model::Chain& chain,
                     const Eigen::VectorXd& q, const CalibrationPoseOptions& o) {
  const Eigen::VectorXd tau = gravity_torques(kin, chain, q);
  Eigen::VectorXd spread = Eigen::VectorXd::Zero(q.size());
  constexpr double kStep = 1e-4;
  for (int i = 0; i < q.size(); ++i) {
    Eigen::VectorXd qi = q;
    qi[i] += kStep;
    spread += ((gravity_torques(kin, chain, qi) - tau) / kStep).cwiseAbs() * o.load_sign_margin_rad;
  }
  for (int j = 0; j < q.size(); ++j)
    if (std::abs(tau[j]) <= spread[j] && std::abs(tau[j]) + spread[j] > o.unloaded_torque_nm)
      return false;
  return true;
}

// Appends the straight joint line from `from` (excluded) to `to`, a
// waypoint every 0.05 rad of the largest joint; false if a waypoint is
// not `clear`.
template <class Clear>
bool joint_line(const Eigen::VectorXd& from, const Eigen::VectorXd& to, const Clear& clear,
                std::vector<Eigen::VectorXd>& out) {
  const int n = std::max(2, static_cast<int>(std::ceil((to - from).cwiseAbs().maxCoeff() / 0.05)));
  bool ok = true;
  for (int i = 1; i <= n; ++i) {
    out.push_back(from + (to - from) * (static_cast<double>(i) / n));
    ok = ok && clear(out.back());
  }
  return ok;
}

}  // namespace

// The pose set: random candidates about the survey pose that keep the
// surveyed board in view, face it within max_tilt_deg and keep the arm
// above it; of these, `views - 1` chosen one by one as the farthest (in
// camera rotation) from those already chosen, so the rotations spread
// about every axis; visited in nearest-neighbour order.
CalibrationPosePlan plan_calibration_poses(const ChainKinematics& kin,
                                           const world::model::Chain& chain,
                                           const world::CameraIntrinsics& k,
                                           const Eigen::VectorXd& q0,
                                           const std::vector<Pose>& tags_in_camera,
                                           const CalibrationPoseOptions& o) {
  CalibrationPosePlan plan;
  const Pose cam0 = kin.camera(q0);
  BoardSighting b;
  Eigen::Vector3d up_sum = Eigen::Vector3d::Zero();
  const double s = o.tag_size_m / 2;
  for (const Pose& t : tags_in_camera) {
    const Pose tag = cam0 * t;
    for (const Eigen::Vector3d& c : {Eigen::Vector3d(-s, s, 0), Eigen::Vector3d(s, s, 0),
                                     Eigen::Vector3d(s, -s, 0), Eigen::Vector3d(-s, -s, 0)})
      b.corners.push_back(tag * c);
    b.point += tag.translation();
    up_sum -= tag.linear().col(2);  // tag z points into the board
  }
  b.point /= static_cast<double>(tags_in_camera.size());
  b.up = up_sum.normalized();
  std::vector<world::kinematics::FrameRef> refs;
  for (int j = 0; j < kin.dof(); ++j) refs.push_back(kin.joint_ref(j));
  refs.push_back(kin.end_dock_ref());
  refs.push_back(kin.camera_ref());
  const auto clear = [&](const Eigen::VectorXd& q) {
    for (const auto& r : refs)
      if ((kin.frame(q, r).translation() - b.point).dot(b.up) < o.clearance_m) return false;
    return true;
  };
  const auto usable = [&](const Eigen::VectorXd& q) {
    if (!kin.within_limits(q) || !clear(q)) return false;
    if (o.approach_against_load && !load_sides_sure(kin, chain, q, o)) return false;
    const Pose cam = kin.camera(q);
    if (cam.linear().col(2).dot(-b.up) < std::cos(o.max_tilt_deg * kDeg)) return false;
    const Pose inv = cam.inverse();
    int in = 0;
    for (const auto& c : b.corners) {
      const Eigen::Vector3d p = inv * c;
      if (p.z() < o.min_distance_m || p.z() > o.max_distance_m) continue;
      const double u = k.fx * p.x() / p.z() + k.cx, v = k.fy * p.y() / p.z() + k.cy;
      if (u >= o.margin_px && v >= o.margin_px && u <= k.width_px - 1 - o.margin_px &&
          v <= k.height_px - 1 - o.margin_px)
        ++in;
    }
    return in >= o.in_view_fraction * static_cast<double>(b.corners.size());
  };
  // Camera rotation of q relative to the survey pose (rotation vector, arm-base frame).
  const auto rotation = [&](const Eigen::VectorXd& q) -> Eigen::Vector3d {
    const Eigen::AngleAxisd aa(kin.camera(q).linear() * cam0.linear().transpose());
    return aa.angle() * aa.axis();
  };
  std::mt19937_64 rng(static_cast<std::uint64_t>(o.seed));
  std::uniform_real_distribution<double> u(-o.range_rad, o.range_rad);
  std::vector<Eigen::VectorXd> pool;
  std::vector<Eigen::Vector3d> pool_rot;
  for (int i = 0; i < o.candidates; ++i) {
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
  while (static_cast<int>(chosen.size()) < o.views) {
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
  if (static_cast<int>(chosen.size()) < o.views)
    return failed(plan,
                  fmt::format("only {} of {} candidate poses keep the board in view (needed {}): "
                              "widen range_rad or max_tilt_deg",
                              pool.size(), o.candidates, o.views));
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
  plan.rotation_spread_min_deg = std::sqrt(std::max(0.0, eig.eigenvalues()[0])) / kDeg;
  plan.rotation_spread_max_deg = std::sqrt(std::max(0.0, eig.eigenvalues()[1])) / kDeg;
  if (plan.rotation_spread_min_deg < o.min_spread_deg)
    return failed(plan,
                  fmt::format("the poses in reach spread the camera's rotation only {:.1f} deg "
                              "about one in-plane axis of the board (expected at least {:.1f}): "
                              "the solve would be ill-conditioned",
                              plan.rotation_spread_min_deg, o.min_spread_deg));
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
    const Eigen::VectorXd start = approach_start(kin, chain, chosen[best], o);
    if (!joint_line(at, start, clear, way)) {
      way.clear();
      joint_line(at, q0, clear, way);
      joint_line(q0, start, clear, way);
    }
    if (o.approach_rad > 0) joint_line(start, chosen[best], clear, way);
    plan.ways.push_back(std::move(way));
    at = chosen[best];
  }
  return plan;
}

}  // namespace dock6d::skills::docking
