// The peer the intrinsics tests compare dock6d with: cv::calibrateCamera on
// the same board corners, from the same starting intrinsics (k3 held, as
// dock6d's default holds it).
#pragma once

#include <opencv2/calib3d.hpp>
#include <vector>

#include "calibration/board_detection.hpp"
#include "world/robot.hpp"

namespace dock6d::testing {

struct OpenCvIntrinsics {
  cv::Mat k;     // 3x3 camera matrix
  cv::Mat dist;  // k1 k2 p1 p2 k3
  double rms_px = 0;
};

inline OpenCvIntrinsics opencv_intrinsics(const calibration::BoardObservations& obs,
                                          const world::CameraIntrinsics& start) {
  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<std::vector<cv::Point2f>> img;
  for (const auto& v : obs.views) {
    obj.emplace_back();
    img.emplace_back();
    for (const auto& tag : v.tags)
      for (int k = 0; k < 4; ++k) {
        obj.back().emplace_back(float(tag.board_m[k].x()), float(tag.board_m[k].y()), 0.f);
        img.back().emplace_back(float(tag.px[k].x()), float(tag.px[k].y()));
      }
  }
  OpenCvIntrinsics out;
  out.k = (cv::Mat_<double>(3, 3) << start.fx, 0, start.cx, 0, start.fy, start.cy, 0, 0, 1);
  out.dist = cv::Mat::zeros(1, 5, CV_64F);
  std::vector<cv::Mat> rv, tv;
  out.rms_px =
      cv::calibrateCamera(obj, img, cv::Size(start.width_px, start.height_px), out.k, out.dist, rv,
                          tv, cv::CALIB_USE_INTRINSIC_GUESS | cv::CALIB_FIX_K3);
  return out;
}

}  // namespace dock6d::testing
