// The pose set of a chain calibration (the record_calibration_views node):
// random candidates about the survey pose that keep the surveyed board in
// view, face it within max_tilt_deg and keep the arm above it; of these,
// `views` chosen one by one as the farthest (in camera rotation) from those
// already chosen, so the rotations spread about every axis; visited in
// nearest-neighbour order, each reached along a short last move that leaves
// every joint's link on a side of its gear play the solve can tell. Over the
// nominal chain and intrinsics only (what the robot reports).
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "world/kinematics/chain_kinematics.hpp"
#include "world/model/chain.hpp"
#include "world/robot.hpp"

namespace dock6d::skills::docking {

// The meanings are the record_calibration_views node's parameters of the
// same names (`dock6d nodes record_calibration_views`).
struct CalibrationPoseOptions {
  int views = 20;
  int seed = 1;
  double tag_size_m = 0.04;
  double range_rad = 0.5;
  int candidates = 3000;
  double max_tilt_deg = 40;
  double min_distance_m = 0.15;
  double max_distance_m = 0.6;
  double in_view_fraction = 0.8;
  double margin_px = 12;
  double clearance_m = 0.06;
  double min_spread_deg = 6;
  double approach_rad = 0.03;
  bool approach_against_load = true;
  double load_sign_margin_rad = 0.035;
  double unloaded_torque_nm = 0.005;
};

struct CalibrationPosePlan {
  // One joint path a pose, from the previous pose (the survey pose first)
  // to that pose: the waypoints after the start, the pose last.
  std::vector<std::vector<Eigen::VectorXd>> ways;
  // The chosen poses' camera rotations' spread (standard deviation) about
  // the two principal axes in the board's plane; 0 when too few were found.
  double rotation_spread_min_deg = 0;
  double rotation_spread_max_deg = 0;
  // Empty: planned. Else why no plan (too few candidates keep the board in
  // view, or their rotations spread too little): no ways then.
  std::string error;
};

// tags_in_camera: the board's tags seen from q0 (each tag's pose in the
// camera frame, tag z into the board).
CalibrationPosePlan plan_calibration_poses(const world::kinematics::ChainKinematics& kin,
                                           const world::model::Chain& chain,
                                           const world::CameraIntrinsics& camera,
                                           const Eigen::VectorXd& q0,
                                           const std::vector<Eigen::Isometry3d>& tags_in_camera,
                                           const CalibrationPoseOptions& o);

}  // namespace dock6d::skills::docking
