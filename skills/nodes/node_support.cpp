// The waypoint follower; see node_support.hpp.
#include "skills/nodes/node_support.hpp"

#include <algorithm>
#include <cmath>

namespace dock6d::skills::nodes {

void WaypointFollower::start(std::vector<Eigen::VectorXd> waypoints, double speed_rad_s, double pass_tol_rad,
                             double final_tol_rad, double stall_s, double now_s, double accel_rad_s2) {
  waypoints_ = std::move(waypoints);
  speed_ = speed_rad_s;
  accel_ = accel_rad_s2;
  lag_tol_ = std::max(pass_tol_rad, 0.02);
  final_tol_ = final_tol_rad;
  stall_s_ = stall_s;
  s_ = 0;
  v_ = 0;
  last_s_time_ = now_s;
  lag_since_s_ = -1;
  index_ = 0;
  arc_.clear();
}

WaypointFollower::State WaypointFollower::step(world::Robot& robot, double now_s) {
  if (waypoints_.empty()) return State::kArrived;
  const Eigen::VectorXd q = robot.joint_positions();
  if (arc_.empty()) {
    // The polyline starts where the arm is.
    if (waypoints_.front().size() != q.size()) return State::kStalled;
    waypoints_.insert(waypoints_.begin(), q);
    arc_.push_back(0);
    for (std::size_t i = 1; i < waypoints_.size(); ++i)
      arc_.push_back(arc_.back() + (waypoints_[i] - waypoints_[i - 1]).cwiseAbs().maxCoeff());
    // Corners: where the polyline turns, the reference's joint velocity
    // would jump (an impulse the rig feels on its pivot); the speed through
    // a corner is held to what keeps that jump within kCornerJump.
    corners_.clear();
    for (std::size_t i = 1; i + 1 < waypoints_.size(); ++i) {
      const double a = arc_[i] - arc_[i - 1], b = arc_[i + 1] - arc_[i];
      if (a < 1e-9 || b < 1e-9) continue;
      const double jump = ((waypoints_[i + 1] - waypoints_[i]) / b - (waypoints_[i] - waypoints_[i - 1]) / a)
                              .cwiseAbs()
                              .maxCoeff();
      const double v_corner = jump > 1e-9 ? kCornerJump / jump : speed_;
      if (v_corner < speed_) corners_.push_back({arc_[i], v_corner});
    }
  }
  const double total = arc_.back();
  const double dt = std::max(0.0, now_s - last_s_time_);
  last_s_time_ = now_s;
  // Trapezoidal profile: accelerate, cruise, brake to stop at the end and
  // to the corner speed before each corner.
  const double remaining = total - s_;
  const double v_brake = std::sqrt(std::max(0.0, 2 * accel_ * remaining));
  double v_target = std::min(speed_, v_brake);
  for (const Corner& c : corners_) {
    if (c.s < s_ - 1e-12) continue;
    v_target = std::min(v_target, std::sqrt(c.v * c.v + 2 * accel_ * (c.s - s_)));
    if (c.s - s_ > speed_ * speed_ / (2 * accel_)) break;  // farther corners cannot bind yet
  }
  v_ = v_ < v_target ? std::min(v_target, v_ + accel_ * dt) : std::max(v_target, v_ - accel_ * dt);
  v_ = std::min(v_, v_target + 1e-12);  // a corner reached with dt too coarse to brake fully: no faster
  s_ = std::min(total, s_ + v_ * dt);
  if (remaining > 0 && v_ < 1e-3 && s_ < total) s_ = std::min(total, s_ + 1e-3 * dt);
  // The reference on the polyline.
  while (index_ + 2 < arc_.size() && arc_[index_ + 1] <= s_) ++index_;
  const double seg = arc_[index_ + 1] - arc_[index_];
  const double u = seg > 1e-12 ? std::clamp((s_ - arc_[index_]) / seg, 0.0, 1.0) : 1.0;
  const Eigen::VectorXd ref = waypoints_[index_] + (waypoints_[index_ + 1] - waypoints_[index_]) * u;
  // Command the reference (a little faster than it moves, so the servo keeps up).
  robot.command_joints(ref, std::max(speed_ * 1.5, 0.2));
  error_ = (ref - q).cwiseAbs().maxCoeff(&worst_joint_);
  if (s_ >= total) {
    if ((waypoints_.back() - q).cwiseAbs().maxCoeff() <= final_tol_) return State::kArrived;
  }
  if (error_ > lag_tol_ + (s_ >= total ? 0.0 : speed_ * 0.1)) {
    if (lag_since_s_ < 0) lag_since_s_ = now_s;
    if (now_s - lag_since_s_ > stall_s_) return State::kStalled;
  } else if (s_ < total || error_ <= final_tol_ * 2) {
    lag_since_s_ = -1;
  } else if (lag_since_s_ < 0) {
    lag_since_s_ = now_s;  // at the end but not settling: counts towards a stall
  } else if (now_s - lag_since_s_ > stall_s_) {
    return State::kStalled;
  }
  return State::kMoving;
}

}  // namespace dock6d::skills::nodes
