// Camera-to-end-effector (eye-in-hand) calibration: where the camera sits
// on the end effector, from images of a fixed tag board and the robot's
// reported end-effector poses.
//
// Easiest path:
//   BoardObservations obs = detect_board(dataset);          // dataset: PoseKind::kEndEffector
//   HandEyeResult r = calibrate_hand_eye(obs, end_effector_poses(dataset), dataset.camera);
//
// Method: each view's board pose by PnP, then Park & Martin's closed form
// (cv::calibrateHandEye, CALIB_HAND_EYE_PARK) for ee_T_camera and the mean
// of base_T_ee * ee_T_camera * camera_T_board for base_T_board. Then one
// least-squares problem on the corner reprojection error (Huber loss):
// ee_T_camera, base_T_board, the intrinsics and a correction of every
// reported end-effector pose, each correction with a Gaussian prior of the
// robot's pose error (robot_translation_sigma_m, robot_rotation_sigma_rad).
// Modelling that error is what makes the estimate better than the closed
// forms once the poses carry ~0.5 mm of error; trusting the poses exactly
// (model_robot_pose_error = false) is not (docs/performance.md).
#pragma once

#include <cmath>
#include <vector>

#include "calibration/board_detection.hpp"
#include "calibration/dataset.hpp"
#include "calibration/solve_summary.hpp"
#include "world/robot.hpp"

namespace dock6d::calibration {

struct HandEyeOptions {
  double corner_sigma_px = 0.3;  // corner noise (px): weighs the images against the priors
  // ... or take it from the fit: solve, set corner_sigma_px to the
  // residual's RMS per axis, solve again (the priors' weight is right only
  // if the images' is).
  bool estimate_corner_sigma = true;
  double min_corner_sigma_px = 0.01;          // floor of the estimate
  double huber_px = 1.0;                      // Huber threshold, px RMS over a tag's 4 corners
  bool model_robot_pose_error = true;         // correct each reported pose (with its prior)
  double robot_translation_sigma_m = 0.5e-3;  // prior on a pose correction, per axis
  double robot_rotation_sigma_rad = 0.05 * M_PI / 180;  // ... per axis
  bool refine_intrinsics = false;                       // else held at the dataset's camera.yaml
  bool estimate_k3 = false;                             // with refine_intrinsics
  int min_views = 5;  // fewer views with the board: DegenerateDataError
  // The end effector's rotations must spread at least this much about two
  // axes (the second singular value of the rotation vectors, deg), else
  // the mount's rotation is undetermined: DegenerateDataError.
  double min_rotation_spread_deg = 5;
  int max_iterations = 100;
};

struct HandEyeResult {
  Pose ee_T_camera = Pose::Identity();
  Pose base_T_board = Pose::Identity();
  world::CameraIntrinsics intrinsics;
  Pose closed_form_ee_T_camera = Pose::Identity();  // Park's, the starting point
  std::vector<Pose> corrected_base_T_ee;            // one per observations.views entry
  SolveSummary summary;
};

// The reported end-effector poses of a dataset, indexed like its poses.
std::vector<Pose> end_effector_poses(const Dataset& dataset);

// `base_T_ee` is indexed by BoardView::pose_index. Throws
// DegenerateDataError for too few views or too little rotation.
HandEyeResult calibrate_hand_eye(const BoardObservations& observations,
                                 const std::vector<Pose>& base_T_ee,
                                 const world::CameraIntrinsics& initial,
                                 const HandEyeOptions& options = {});

// The OpenCV hand-eye methods, for the closed-form start and for
// comparison: cv::calibrateHandEye with `method` (a cv::HandEyeCalibrationMethod)
// on base_T_ee[i] and camera_T_board[i].
Pose opencv_hand_eye(const std::vector<Pose>& base_T_ee, const std::vector<Pose>& camera_T_board,
                     int method);

// How much a set of rotations turns about its two most turned axes: the
// second largest singular value (deg, RMS) of the rotation vectors of
// R_0^T R_i. Near 0 when all rotations share one axis.
double rotation_spread_deg(const std::vector<Pose>& poses);

// The chordal mean of poses (rotation by quaternion averaging).
Pose mean_pose(const std::vector<Pose>& poses);

}  // namespace dock6d::calibration
