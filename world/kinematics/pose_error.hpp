// Pose error measures between an achieved pose and a target pose.
//
// - position_error: Euclidean distance of the origins (m).
// - euler_error: the paper's orientError (Algorithm 2, Eq. 1): the magnitude
//   of the vector of Euler angles of the rotational difference
//   R_diff = R_target^T * R_achieved, extracted as Z-Y-X (yaw, pitch, roll)
//   with pitch in [-pi/2, pi/2]. For small errors it equals the angle-axis
//   magnitude; for large ones it depends on the convention (the paper does
//   not name one; Z-Y-X is documented here).
// - angle_axis_error: the rotation angle of R_diff in [0, pi] (rad), the
//   convention-free measure the solvers' tolerances use.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace dock6d::world::kinematics {

using Pose = Eigen::Isometry3d;

double position_error(const Pose& achieved, const Pose& target);
double angle_axis_error(const Eigen::Matrix3d& achieved, const Eigen::Matrix3d& target);
inline double angle_axis_error(const Pose& achieved, const Pose& target) {
  return angle_axis_error(achieved.linear(), target.linear());
}
// Z-Y-X Euler angles (roll, pitch, yaw) of R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Vector3d euler_zyx(const Eigen::Matrix3d& r);
double euler_error(const Eigen::Matrix3d& achieved, const Eigen::Matrix3d& target);
inline double euler_error(const Pose& achieved, const Pose& target) {
  return euler_error(achieved.linear(), target.linear());
}

// Rotation vector (axis * angle, angle in [0, pi]) of r; stable near 0 and pi.
Eigen::Vector3d rotation_log(const Eigen::Matrix3d& r);

}  // namespace dock6d::world::kinematics
