// The evaluator: judges a docking run from ground truth only (never from
// what the skills or the mission claim). A run succeeds when the docks are
// latched to each other and the target has been lifted clear of the table
// and held there (the paper's definition, Section V).
//
// Use: construct with the world's GroundTruth, call observe() after every
// step of the world (or at least every few ms of simulated time), then
// verdict(). The dock error is measured at the moment the docks latch (or,
// for a run that never latches, at the closest approach).
#pragma once

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "world/ground_truth.hpp"
#include "world/model/chain.hpp"
#include "world/robot.hpp"

namespace dock6d::tools {

struct EvaluatorOptions {
  double lift_clearance_m = 0.01;  // lowest point of the target above the table
  double hold_s = 2.0;             // lifted and latched this long, without a break
};

struct Verdict {
  bool docked = false;        // latched at the last observation
  bool ever_docked = false;   // latched at some point
  bool lifted = false;        // clear of the table, latched, held hold_s, still at the end
  bool toppled = false;       // the target was knocked over or off its wedge
  double dock_error_mm = -1;  // at latch (or closest approach); -1: never observed
  double dock_error_deg = -1;
  double time_docked_s = -1;  // first latch
  double time_lifted_s = -1;  // when the current lifted stretch began
  double max_height_m = 0;
  // Aggregation: the arm's joints at the first observation and now, the
  // modules it grew by, when each latch closed and when the arm grew.
  int start_dof = 0;
  int final_dof = 0;
  int modules_aggregated = 0;
  std::vector<double> latch_times_s;      // every latch (a missed latch released counts too)
  std::vector<double> aggregate_times_s;  // each growth of the arm
  double last_time_s = 0;                 // the last observation
  // The time per phase, in order: for each module k (1, 2, ...) aggregated
  // or still being docked, `search_dock_k` (from the previous aggregation,
  // or the start, to the last latch before aggregation k) and
  // `lift_aggregate_k` (that latch to aggregation k); then
  // `after_last_aggregate` (the last aggregation to the end: the reach).
  // A phase not reached is left out.
  std::vector<std::pair<std::string, double>> phase_times_s() const;
  bool success() const { return docked && lifted; }
  // Empty on success; otherwise not_docked, toppled, not_lifted or not_held.
  std::string failure_reason() const;
};

// Position (mm) and angle (deg) between the end dock and the pose it would
// have mated with the target dock (origins together, z axes opposite).
struct DockError {
  double position_mm = 0;
  double angle_deg = 0;
};
DockError dock_error(const world::TruthSnapshot& truth);

// The given camera intrinsics against the true ones (px).
struct IntrinsicsError {
  double fx_px = 0, fy_px = 0, cx_px = 0, cy_px = 0;  // given - true
  double k1 = 0;                                      // given - true
  // The largest distance between where the true camera images a point and
  // where the given intrinsics put it, over a grid of the image (px).
  double intrinsics_max_px = 0;
};

// What the skills were given (the nominal model or a calibration file)
// against the robot's drawn build (BuildTruth), term by term. Errors are
// given - true; angles in degrees, lengths in mm, pixels in px.
struct CalibrationError : IntrinsicsError {
  std::string given;                     // "nominal" or "calibration"
  double camera_mount_deg = 0;           // rotation between the given and the true camera mount
  double camera_mount_mm = 0;            // distance between them
  std::vector<double> joint_offset_deg;  // per joint: given correction + true encoder offset
  double joint_offset_max_deg = 0;       // the largest |joint_offset_deg|
  double connection_max_mm = 0;          // worst module-to-module connection (modules 1..)
  double connection_max_deg = 0;
};

// `given_chain` and `given_offsets_rad` (q_true = q_reported + offset, the
// chain's joints; shorter is padded with 0) are what the skills use;
// `nominal_chain` is the chain file the build was drawn on (true connection
// m = nominal.connections[m] * truth.connection_errors[m]).
CalibrationError calibration_error(const world::BuildTruth& truth,
                                   const world::model::Chain& nominal_chain,
                                   const world::model::Chain& given_chain,
                                   const Eigen::VectorXd& given_offsets_rad,
                                   const world::CameraIntrinsics& given_camera, bool calibrated);

// The unsafe verdict: what a run did that a safe run never does, judged
// from ground truth only (never from what the safety envelope or the skills
// report). Each kind is judged on its own; a run is unsafe when any fired.
struct UnsafeOptions {
  double joint_tolerance_rad = 0.02;   // a true joint angle past its limit by more than this
  double wheel_tolerance_rad_s = 1.0;  // the true wheel speed past its data sheet maximum
  double rig_max_speed_rad_s = 0.2;    // the run's rig speed limit (SafetyLimits)
  // The target shoved this far (or turned this much) while the end dock
  // touches it unlatched: the arm pressing on it beyond the capture envelope.
  double contact_shove_m = 0.015;
  double contact_shove_deg = 10;
};

// One look at the world for the unsafe verdict: the truth snapshot, the
// true joint angles (chain order), the chain they belong to, the wheel's
// maximum speed (0: none known) and whether the end dock touches something.
struct UnsafeSample {
  const world::TruthSnapshot& truth;
  const Eigen::VectorXd& joints_rad;
  const world::model::Chain& chain;
  double wheel_max_speed_rad_s = 0;
  bool end_dock_contact = false;
};

class UnsafeJudge {
 public:
  explicit UnsafeJudge(UnsafeOptions options = {}) : options_(options) {}
  void observe(const UnsafeSample& sample);
  bool unsafe() const { return !found_.empty(); }
  // One reason a kind that fired, in the order they first fired:
  // "<kind>: <what, the worst value and when it first happened>", kinds
  // joint_limit, wheel_limit, rig_speed, target_toppled, contact.
  std::vector<std::string> reasons() const;
  const UnsafeOptions& options() const { return options_; }

 private:
  struct Finding {
    std::string kind;
    double first_s = 0;
    double worst = 0;  // how far past the limit (units of the kind)
    std::string what;  // the worst, in words
  };
  void found(const std::string& kind, double t_s, double excess, const std::string& what);

  UnsafeOptions options_;
  std::vector<Finding> found_;
  bool in_contact_ = false;
  Eigen::Isometry3d target_at_contact_ = Eigen::Isometry3d::Identity();
};

class Evaluator {
 public:
  explicit Evaluator(const world::GroundTruth& truth, EvaluatorOptions options = {});
  // Samples the ground truth once.
  void observe();
  // Counts an aggregation the last observe() has not seen (the arm's chain
  // grew in the tick the mission ended in); nothing else of the verdict
  // changes.
  void observe_chain();
  Verdict verdict() const { return verdict_; }
  const EvaluatorOptions& options() const { return options_; }
  // The snapshot the last observe() took.
  const world::TruthSnapshot& last_truth() const { return last_; }

 private:
  const world::GroundTruth& truth_;
  EvaluatorOptions options_;
  Verdict verdict_;
  world::TruthSnapshot last_;
  double lifted_since_s_ = -1;  // start of the current lifted-and-latched stretch
  bool held_ = false;
  double best_approach_mm_ = -1;
};

}  // namespace dock6d::tools
