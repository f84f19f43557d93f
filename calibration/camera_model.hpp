// The camera and pose models the calibration problems share, templated for
// Ceres' automatic differentiation.
//
// Camera: OpenCV's pinhole with Brown-Conrady distortion (k1 k2 p1 p2 k3),
// so cv::projectPoints gives the same pixels. Intrinsics are one block of
// 9: fx fy cx cy k1 k2 p1 p2 k3.
//
// Poses are estimated as corrections of a starting pose: T = T0 * D(delta)
// with delta = (rotation vector, translation) in T0's child frame, so a
// correction, its prior and its standard deviation read in radians and
// metres of the frame it moves.
#pragma once

#include <ceres/rotation.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

#include "world/robot.hpp"

namespace dock6d::calibration {

inline constexpr int kIntrinsicsSize = 9;  // fx fy cx cy k1 k2 p1 p2 k3
inline constexpr int kPoseDeltaSize = 6;   // rx ry rz tx ty tz

// A rigid transform with a scalar type (rotation matrix + translation).
template <typename T>
struct Rigid {
  Eigen::Matrix<T, 3, 3> r = Eigen::Matrix<T, 3, 3>::Identity();
  Eigen::Matrix<T, 3, 1> t = Eigen::Matrix<T, 3, 1>::Zero();

  static Rigid from(const Eigen::Isometry3d& p) {
    Rigid out;
    out.r = p.linear().template cast<T>();
    out.t = p.translation().template cast<T>();
    return out;
  }
  Rigid operator*(const Rigid& o) const {
    Rigid out;
    out.r = r * o.r;
    out.t = r * o.t + t;
    return out;
  }
  Eigen::Matrix<T, 3, 1> operator*(const Eigen::Matrix<T, 3, 1>& p) const { return r * p + t; }
  Rigid inverse() const {
    Rigid out;
    out.r = r.transpose();
    out.t = -(out.r * t);
    return out;
  }
};

// D(delta): rotation vector delta[0..2], translation delta[3..5].
template <typename T>
Rigid<T> pose_delta(const T* delta) {
  Rigid<T> d;
  ceres::AngleAxisToRotationMatrix(delta, ceres::ColumnMajorAdapter3x3(d.r.data()));
  d.t = Eigen::Matrix<T, 3, 1>(delta[3], delta[4], delta[5]);
  return d;
}

// Rotation by `angle` about the unit axis `a` (Rodrigues).
template <typename T>
Eigen::Matrix<T, 3, 3> axis_rotation(const Eigen::Vector3d& a, const T& angle) {
  using std::cos;
  using std::sin;
  const T c = cos(angle), s = sin(angle);
  Eigen::Matrix<T, 3, 3> k;
  k << T(0), T(-a.z()), T(a.y()), T(a.z()), T(0), T(-a.x()), T(-a.y()), T(a.x()), T(0);
  const Eigen::Matrix3d aat = a * a.transpose();
  return Eigen::Matrix<T, 3, 3>::Identity() * c + aat.cast<T>() * (T(1) - c) + k * s;
}

// Pixel of a camera-frame point (z > 0 assumed) through intrinsics `k`
// (fx fy cx cy k1 k2 p1 p2 k3), as cv::projectPoints computes it.
template <typename T>
Eigen::Matrix<T, 2, 1> project(const T* k, const Eigen::Matrix<T, 3, 1>& p) {
  const T x = p.x() / p.z(), y = p.y() / p.z();
  const T r2 = x * x + y * y;
  const T radial = T(1) + r2 * (k[4] + r2 * (k[5] + r2 * k[8]));
  const T xd = x * radial + T(2) * k[6] * x * y + k[7] * (r2 + T(2) * x * x);
  const T yd = y * radial + k[6] * (r2 + T(2) * y * y) + T(2) * k[7] * x * y;
  return {k[0] * xd + k[2], k[1] * yd + k[3]};
}

// One tag's four corners on the board (board frame, metres) and where they
// were seen (pixels): the reprojection residuals the hand-eye and chain
// problems share, (projected - seen) / sigma for u and v of each corner.
struct TagReprojection {
  Eigen::Isometry3d b0;  // the board's initial pose in the base frame
  std::array<Eigen::Vector3d, 4> board_m;
  std::array<Eigen::Vector2d, 4> px;
  double inv_sigma;

  // base_T_cam: the camera; db: the board's pose delta (6); k: the
  // intrinsics (9); r: 8 residuals.
  template <typename T>
  void residuals(const Rigid<T>& base_T_cam, const T* db, const T* k, T* r) const {
    const Rigid<T> base_T_board = Rigid<T>::from(b0) * pose_delta(db);
    const Rigid<T> cam_T_board = base_T_cam.inverse() * base_T_board;
    for (int c = 0; c < 4; ++c) {
      const Eigen::Matrix<T, 2, 1> uv = project(k, cam_T_board * board_m[c].template cast<T>());
      r[2 * c] = (uv.x() - T(px[c].x())) * T(inv_sigma);
      r[2 * c + 1] = (uv.y() - T(px[c].y())) * T(inv_sigma);
    }
  }
};

inline std::array<double, kIntrinsicsSize> to_block(const world::CameraIntrinsics& c) {
  std::array<double, kIntrinsicsSize> k{c.fx, c.fy, c.cx, c.cy, 0, 0, 0, 0, 0};
  for (std::size_t i = 0; i < c.distortion.size() && i < 5; ++i) k[4 + i] = c.distortion[i];
  return k;
}

inline world::CameraIntrinsics from_block(const double* k, int width_px, int height_px) {
  world::CameraIntrinsics c;
  c.width_px = width_px;
  c.height_px = height_px;
  c.fx = k[0];
  c.fy = k[1];
  c.cx = k[2];
  c.cy = k[3];
  c.distortion = {k[4], k[5], k[6], k[7], k[8]};
  return c;
}

// T0 * D(delta) in double.
inline Eigen::Isometry3d apply_delta(const Eigen::Isometry3d& t0, const double* delta) {
  const Rigid<double> d = pose_delta(delta);
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = d.r;
  out.translation() = d.t;
  return t0 * out;
}

// Rotation angle (rad) and translation distance (m) between two poses.
inline double rotation_error_rad(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}
inline double translation_error_m(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).norm();
}

}  // namespace dock6d::calibration
