// Ground truth of a world: for the evaluator and tests only. No skill may
// include this file (tests/architecture_test keeps skills/ away from it).
#pragma once

#include <Eigen/Geometry>

namespace dock6d::world {

struct TruthSnapshot {
  double time_s = 0;
  double rig_angle_rad = 0;
  double rig_rate_rad_s = 0;
  double wheel_speed_rad_s = 0;
  Eigen::Isometry3d end_dock_in_table = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d camera_in_table = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d target_dock_in_table = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d target_body_in_table = Eigen::Isometry3d::Identity();
  bool docked = false;          // the docks are latched to each other
  bool target_on_table = true;  // the target touches the table (or wedge)
  double target_height_m = 0;   // lowest point of the target above the table
  bool target_toppled = false;  // knocked over or off its wedge
};

class GroundTruth {
 public:
  virtual ~GroundTruth() = default;
  virtual TruthSnapshot truth() const = 0;
};

}  // namespace dock6d::world
