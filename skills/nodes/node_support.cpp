// The waypoint follower; see node_support.hpp.
#include "skills/nodes/node_support.hpp"

namespace dock6d::skills::nodes {

void WaypointFollower::start(std::vector<Eigen::VectorXd> waypoints, double speed_rad_s,
                             double pass_tol_rad, double final_tol_rad, double stall_s, double now_s) {
  waypoints_ = std::move(waypoints);
  index_ = 0;
  speed_ = speed_rad_s;
  pass_tol_ = pass_tol_rad;
  final_tol_ = final_tol_rad;
  stall_s_ = stall_s;
  best_error_ = 1e9;
  best_at_s_ = now_s;
  commanded_ = false;
}

WaypointFollower::State WaypointFollower::step(world::Robot& robot, double now_s) {
  if (waypoints_.empty()) return State::kArrived;
  const Eigen::VectorXd q = robot.joint_positions();
  while (true) {
    const Eigen::VectorXd& w = waypoints_[index_];
    if (w.size() != q.size()) return State::kStalled;
    error_ = (w - q).cwiseAbs().maxCoeff();
    const bool last = index_ + 1 == waypoints_.size();
    if (error_ <= (last ? final_tol_ : pass_tol_)) {
      if (last) return State::kArrived;
      ++index_;
      commanded_ = false;
      best_error_ = 1e9;
      best_at_s_ = now_s;
      continue;
    }
    break;
  }
  if (!commanded_) {
    robot.command_joints(waypoints_[index_], speed_);
    commanded_ = true;
  }
  if (error_ < best_error_ - 1e-3) {
    best_error_ = error_;
    best_at_s_ = now_s;
  } else if (now_s - best_at_s_ > stall_s_) {
    return State::kStalled;
  }
  return State::kMoving;
}

}  // namespace dock6d::skills::nodes
