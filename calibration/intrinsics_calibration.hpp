// Camera intrinsics (pinhole + Brown-Conrady distortion) from tag-board
// images, on corner reprojection error.
//
// Easiest path:
//   BoardObservations obs = detect_board(dataset);
//   IntrinsicsResult r = calibrate_intrinsics(obs, dataset.camera);
//   if (r.summary.usable) use(r.intrinsics);
//
// Each view's board pose starts from cv::solvePnP with the starting
// intrinsics; then the intrinsics and every board pose are refined jointly
// with a Huber loss on each tag's corners. The result is the same model as
// cv::calibrateCamera's (k1 k2 p1 p2 k3), which the tests cross-check.
#pragma once

#include <vector>

#include "calibration/board_detection.hpp"
#include "calibration/dataset.hpp"
#include "calibration/solve_summary.hpp"
#include "world/robot.hpp"

namespace dock6d::calibration {

struct IntrinsicsOptions {
  double corner_sigma_px = 0.3;     // corner noise the sigmas assume (px)
  double huber_px = 1.0;            // Huber threshold, px RMS over a tag's 4 corners
  bool estimate_tangential = true;  // p1, p2 (else held at the start)
  bool estimate_k3 = false;         // k3 (held by default: poorly determined by a 65 deg lens)
  int min_views = 4;                // fewer views with the board: DegenerateDataError
  double min_tilt_spread_deg =
      10;  // board orientations must differ this much (DegenerateDataError)
  int max_iterations = 100;
};

struct IntrinsicsResult {
  world::CameraIntrinsics intrinsics;
  std::vector<Pose> camera_T_board;  // one per observations.views entry
  SolveSummary summary;
};

// Throws DegenerateDataError when there are too few views or their board
// orientations are too alike to separate focal length from distance.
IntrinsicsResult calibrate_intrinsics(const BoardObservations& observations,
                                      const world::CameraIntrinsics& initial,
                                      const IntrinsicsOptions& options = {});

// The board pose in one view by cv::solvePnP (iterative) with intrinsics `k`.
Pose board_pose_pnp(const BoardView& view, const world::CameraIntrinsics& k);

// The maximum angle (deg) between the board normals of any two poses
// (camera_T_board), a measure of how much the views turn the board.
double board_tilt_spread_deg(const std::vector<Pose>& camera_T_board);

}  // namespace dock6d::calibration
