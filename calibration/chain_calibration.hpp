// Kinematic calibration of a module chain with its camera: joint zero
// offsets, the connection between each pair of mated modules, the camera
// mount on the end dock, the board's pose and the intrinsics, jointly,
// from joint angles and images of a fixed tag board.
//
// Easiest path:
//   Dataset d = read_dataset(dir, PoseKind::kJoints);
//   ChainCalibrationResult r = calibrate_chain(chain, detect_board(d), joint_angles(d), d.camera);
//   r.summary.held   // what the data could not tell apart, and so was held
//
// Model. The true joint angle is the reported one plus its zero offset:
// q_true = q + offset. Connection m (module m's dock A in module m-1's
// dock B) is the nominal one times a correction D(dc_m); the camera mount
// is the start times D(dcam); the board base_T_board times D(db)
// (camera_model.hpp). Each tag's corners are one residual block with a
// Huber loss; the offsets and connection corrections have Gaussian priors.
//
// Identifiability. Some parameters are exactly interchangeable whatever
// the data: the first joint's offset with the board's pose, the last
// joint's with the camera mount, and the offsets of the two joints next to
// a connection with that connection's correction. Before solving, the
// Jacobian's columns at the start are taken in the order intrinsics,
// board, camera mount, connections, joint offsets, and each one the
// earlier ones already span (within identifiability_tolerance) is held at
// its start: the summary lists them. What the data does determine is then
// unique, and each free parameter gets its standard deviation from Ceres'
// covariance.
//
// A floating base (options.base_pivot): view i sees the board from the
// arm turned by its own angle a_i about the pivot axis, so the board's pose
// in the arm-base frame of view i is P(a_i)^-1 base_T_board (P: the turn
// about the axis); a_i is estimated with the rest.
//
// Gear play (options.gear_play): the link of joint j at view i is at
// q + offset_j + s_ij b_j, s_ij the side of the play it rests on
// (gear_play_sides).
//
// Start. The board and the camera mount come from Park's closed form on
// the nominal chain's end-dock poses (hand_eye.hpp); offsets and
// corrections start at zero, the intrinsics at camera.yaml.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "calibration/board_detection.hpp"
#include "calibration/dataset.hpp"
#include "calibration/solve_summary.hpp"
#include "world/model/chain.hpp"
#include "world/robot.hpp"

namespace dock6d::calibration {

struct ChainCalibrationOptions {
  double corner_sigma_px = 0.3;  // corner noise (px): weighs the images against the priors
  double huber_px = 1.0;         // Huber threshold, px RMS over a tag's 4 corners
  double offset_prior_sigma_rad = 2 * M_PI / 180;      // prior on each joint offset (mean 0)
  double connection_prior_sigma_m = 2e-3;              // prior on a connection correction, per axis
  double connection_prior_sigma_rad = 2 * M_PI / 180;  // ... rotation, per axis
  bool refine_intrinsics = true;                       // else held at camera.yaml
  bool estimate_k3 = false;                            // with refine_intrinsics
  // p1, p2 with refine_intrinsics. Held (at camera.yaml's) by default: they
  // trade off with the principal point, and the principal point with the
  // camera mount's rotation (docs/performance.md, Calibration).
  bool estimate_tangential = false;
  double identifiability_tolerance = 1e-6;  // relative, see the header comment
  int min_views = 10;                       // fewer views with the board: DegenerateDataError
  double min_rotation_spread_deg = 5;       // as in HandEyeOptions
  int max_iterations = 200;
  // With a pivot, each view gets its own base angle about it
  // ("base_angle[i]", prior base_angle_prior_sigma_rad); the board's pose
  // takes a turn common to all views, so one of them is held (the
  // identifiability check finds it).
  std::optional<BasePivot> base_pivot;
  double base_angle_prior_sigma_rad = 5 * M_PI / 180;
  // With gear play, each joint gets a half play b ("gear_play[j]"): the link
  // angle is q_reported + offset + side * b, side (+1 or -1) from the
  // gravity torque on the joint at the view (the chain's masses) or the
  // approach (GearPlay). A joint on the same side in every view has its b
  // held (it is its offset).
  std::optional<GearPlay> gear_play;
  double gear_play_prior_sigma_rad = 0.5 * M_PI / 180;
};

struct ChainCalibrationResult {
  Eigen::VectorXd base_angles_rad;       // with a base pivot: each view's (by BoardView order)
  Eigen::VectorXd joint_offsets_rad;     // q_true = q_reported + offset; 0 where held
  Eigen::VectorXd gear_play_rad;         // with gear play: each joint's half play (0 where held)
  std::vector<std::string> joint_names;  // "m1.pitch_a", ...
  std::vector<Pose> connections;         // calibrated; [0] is unused (identity)
  Pose camera_in_end_dock = Pose::Identity();
  Pose base_T_board = Pose::Identity();
  world::CameraIntrinsics intrinsics;
  // The nominal chain with the calibrated connections and camera mount,
  // each joint's origin turned by its offset (so that its FK at the
  // reported angles is the calibrated one).
  world::model::Chain calibrated_chain;
  SolveSummary summary;
};

// The joint angles of a dataset (PoseKind::kJoints), indexed like its poses.
std::vector<Eigen::VectorXd> joint_angles(const Dataset& dataset);

// `joints_rad` is indexed by BoardView::pose_index. Throws
// std::invalid_argument when a joint vector's size is not chain.dof() or
// the camera is not on the last module, DegenerateDataError for too few
// views for the free parameters or too little rotation.
ChainCalibrationResult calibrate_chain(const world::model::Chain& chain,
                                       const BoardObservations& observations,
                                       const std::vector<Eigen::VectorXd>& joints_rad,
                                       const world::CameraIntrinsics& initial,
                                       const ChainCalibrationOptions& options = {});

// The side of its gear play each joint's link rests on at joint angles q
// (+1: ahead of the motor, -1: behind): the sign of the gravity torque on
// the joint from everything beyond it (the chain's link masses), or
// play.approach_side where that torque is below play.unloaded_torque_nm
// (with play.approach_against_load: where it is exactly 0).
Eigen::VectorXd gear_play_sides(const world::model::Chain& chain, const Eigen::VectorXd& q,
                                const GearPlay& play);

// The camera pose in the arm-base frame of `chain` at joint angles `q`
// with offsets, connection corrections (6 per connection, modules 1..n-1)
// and camera correction applied; what calibrate_chain models (exposed for
// tests).
Pose chain_camera_pose(const world::model::Chain& chain, const Eigen::VectorXd& q,
                       const Eigen::VectorXd& offsets_rad,
                       const std::vector<double>& connection_deltas,
                       const std::array<double, 6>& camera_delta);

}  // namespace dock6d::calibration
