// The camera of the design (DESIGN.md section 1), for the synthetic scenes
// of calibration/ and the tests.
#pragma once

#include <cmath>

#include "world/robot.hpp"

namespace dock6d::world {

// 640x480, 65 deg horizontal field of view, the principal point at the image
// centre, no distortion given.
inline CameraIntrinsics design_camera() {
  CameraIntrinsics k;
  k.width_px = 640;
  k.height_px = 480;
  k.fx = k.fy = 320.0 / std::tan(65.0 / 2 * M_PI / 180);
  k.cx = 319.5;
  k.cy = 239.5;
  return k;
}

}  // namespace dock6d::world
