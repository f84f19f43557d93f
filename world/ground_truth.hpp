// Ground truth of a world: for the evaluator and tests only. No skill may
// include this file (tests/architecture_test keeps skills/ away from it).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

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
  int arm_modules = 0;          // modules in the arm now (it grows by each aggregation)
  int arm_dof = 0;              // its joints
};

// The drawn build of the robot (its build errors, see NoiseProfile's
// build_* terms): the true values the nominal model misses. Nothing of it
// is readable through Robot.
struct BuildTruth {
  std::uint64_t build_seed = 0;
  bool has_errors = false;                                               // false: the nominal robot
  Eigen::Isometry3d camera_in_end_dock = Eigen::Isometry3d::Identity();  // true mount
  // Error terms: true = nominal * error (mount, connections); true encoder
  // reading = angle + offset.
  Eigen::Isometry3d camera_mount_error = Eigen::Isometry3d::Identity();
  std::vector<double> joint_zero_offsets_rad;  // chain order, the arm's own joints
  // One per module of the arm: [m] is module m's dock A off the nominal
  // mating on module m-1's dock B ([0], the base mount, stays identity).
  std::vector<Eigen::Isometry3d> connection_errors;
  // One per latch of the run, in order: a module docked during the run is a
  // new connection with a new error (in the arm's end dock frame, on top of
  // the residual misalignment the latch holds).
  std::vector<Eigen::Isometry3d> latch_errors;
  double fx = 0, fy = 0, cx = 0, cy = 0;  // true pinhole
  std::vector<double> distortion;         // true k1 k2 p1 p2 k3
};

class GroundTruth {
 public:
  virtual ~GroundTruth() = default;
  virtual TruthSnapshot truth() const = 0;
  // The true build (default: none known).
  virtual BuildTruth build_truth() const { return {}; }
};

}  // namespace dock6d::world
