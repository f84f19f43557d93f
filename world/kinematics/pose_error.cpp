// Pose error measures (see pose_error.hpp for the conventions).
#include "world/kinematics/pose_error.hpp"

#include <algorithm>
#include <cmath>

namespace dock6d::world::kinematics {

double position_error(const Pose& achieved, const Pose& target) {
  return (achieved.translation() - target.translation()).norm();
}

double angle_axis_error(const Eigen::Matrix3d& achieved, const Eigen::Matrix3d& target) {
  const Eigen::Matrix3d d = target.transpose() * achieved;
  const Eigen::Vector3d v(d(2, 1) - d(1, 2), d(0, 2) - d(2, 0), d(1, 0) - d(0, 1));
  // atan2 of sin and cos stays accurate at both ends of [0, pi].
  return std::atan2(0.5 * v.norm(), 0.5 * (d.trace() - 1.0));
}

Eigen::Vector3d euler_zyx(const Eigen::Matrix3d& r) {
  const double pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  const double roll = std::atan2(r(2, 1), r(2, 2));
  const double yaw = std::atan2(r(1, 0), r(0, 0));
  return {roll, pitch, yaw};
}

double euler_error(const Eigen::Matrix3d& achieved, const Eigen::Matrix3d& target) {
  return euler_zyx(target.transpose() * achieved).norm();
}

Eigen::Vector3d rotation_log(const Eigen::Matrix3d& r) {
  const Eigen::Vector3d v(r(2, 1) - r(1, 2), r(0, 2) - r(2, 0), r(1, 0) - r(0, 1));
  const double s = 0.5 * v.norm();
  const double c = 0.5 * (r.trace() - 1.0);
  const double angle = std::atan2(s, c);
  if (angle < 1e-6) return 0.5 * v;  // sin(angle)/angle ~ 1
  if (angle < M_PI - 1e-4) return v * (angle / (2.0 * s));
  // Near pi the skew part vanishes: the axis is the column of R + I with the
  // largest norm, signed to agree with v.
  const Eigen::Matrix3d b = 0.5 * (r + Eigen::Matrix3d::Identity());
  int i = 0;
  b.diagonal().maxCoeff(&i);
  Eigen::Vector3d axis = b.col(i) / std::sqrt(std::max(b(i, i), 1e-300));
  axis.normalize();
  if (axis.dot(v) < 0) axis = -axis;
  return axis * angle;
}

}  // namespace dock6d::world::kinematics
