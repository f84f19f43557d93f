// What record_calibration_views leaves on the blackboard for a solve: the
// frames it took of the calibration board and the encoder readings at each
// (what hardware gives: nothing of the true build), with the nominal
// intrinsics the robot reports. The blackboard type "calibration_views".
#pragma once

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "executive/value.hpp"
#include "world/robot.hpp"

namespace dock6d::skills {

struct CalibrationView {
  cv::Mat image;               // the camera frame as delivered (BGR)
  double stamp_s = 0;          // its exposure time (robot clock)
  Eigen::VectorXd joints_rad;  // encoder readings, averaged while the arm stood
  int board_tags = 0;          // board tags the recorder detected in it
};

struct CalibrationViews {
  std::vector<CalibrationView> views;
  world::CameraIntrinsics camera;  // nominal, as the robot reports them
  std::string chain_name;          // the chain the joint angles are of
  int dof = 0;
  // The rig's pivot from its data sheet (Robot::rig(), arm-base frame), when
  // known: the arm's moves turn the base about it between the views.
  bool has_pivot = false;
  Eigen::Vector3d pivot_point_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d pivot_axis = Eigen::Vector3d::UnitZ();
  // Every pose was reached from below (-1) or above (+1) in every joint; 0:
  // either (the side of a joint's gear play is then not known).
  int approach_side = 0;
  // Every joint at every pose was reached moving against its gravity load
  // (the nominal chain's), approach_side only where that load is 0.
  bool approach_against_load = false;
  // The spread of the views' camera rotations about the board's two in-plane
  // axes (deg, the standard deviation along the weaker and the stronger of
  // the two directions), as planned on the nominal model.
  double rotation_spread_min_deg = 0;
  double rotation_spread_max_deg = 0;
};

}  // namespace dock6d::skills

template <>
struct dock6d::exec::ValueTraits<dock6d::skills::CalibrationViews> {
  static constexpr std::string_view name = "calibration_views";
  static std::string format(const dock6d::skills::CalibrationViews& v) {
    return std::to_string(v.views.size()) + " views of the calibration board (" + v.chain_name +
           ")";
  }
};
