// The docking path: from the arm's current joints to a pre-dock pose on the
// target dock's axis, then a straight approach along the dock normal, so the
// end dock comes in face-on instead of bumping the target from the side (the
// paper's failures). Time-parametrised within the joint speed limits.
//
// Easiest path:
//   auto ik = make_ik_solver("fast", kin);
//   DockPath path = plan_dock_path(kin, *ik, robot.joint_positions(), target_dock_in_base);
//   if (path.ok()) for (i...) robot.command_joints(path.q[i], ...) until path.t_s[i]
//
// Frames: `target_dock` is the target's dock frame in the arm-base frame (z
// out of its face). Mated, the end dock's frame is target_dock *
// model::mated_connection(turn): same origin, z opposite; the planner tries
// the dock's four 90-degree turns and keeps the solvable one nearest the
// current joints.
//
// Path: q[0] = current joints; the transfer to the pre-dock pose is a
// straight line in joint space (or two, via a detour point high on the
// axis, when the direct one would enter the keep-out zone about the target)
// cut into steps of at most max_transfer_step_rad; from index approach_begin on, every waypoint is an
// IK solution for a pose on the dock axis (standoff_m above the face down to
// -press_m through it), each seeded from the one before and checked for
// continuity (no joint moves more than max_approach_step_rad between
// waypoints: no branch flips).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "skills/plan/ik_solver.hpp"
#include "world/kinematics/chain_kinematics.hpp"

namespace dock6d::skills::plan {

struct DockPathOptions {
  double standoff_m = 0.03;              // pre-dock pose: this far out along the target's normal
  double press_m = 0.002;                // the approach ends this far past the face (latching push)
  double approach_step_m = 0.002;        // waypoint spacing on the axis
  double approach_speed_m_s = 0.01;      // end-dock speed along the axis
  double speed_fraction = 0.5;           // joints move at most this fraction of their limit
  double max_transfer_step_rad = 0.05;   // joint-space spacing of the transfer waypoints
  double max_approach_step_rad = 0.1;    // continuity: largest joint change between approach waypoints
  // Keep-out zone of the transfer (the paper's failures bumped the target):
  // a cylinder of keep_out_radius_m about the target's axis, up to
  // clearance_m above its face, which no transfer waypoint after the start
  // may enter. When the direct transfer would, it goes through a point
  // detour_height_m above the pre-dock pose on the axis instead.
  double keep_out_radius_m = 0.07;
  double clearance_m = 0.01;
  double detour_height_m = 0.06;
  // A goal the solver cannot meet exactly is still used when it is within
  // the dock's capture envelope (the teeth forgive a few mm and degrees).
  double accept_position_m = 0.002;
  double accept_rotation_rad = 0.035;
  std::vector<double> turns_deg = {0, 90, 180, 270};  // mating turns tried about the normal
};

enum class DockPathStatus {
  kOk,              // every waypoint within the solver's tolerance
  kApproximate,     // some waypoint only within the accept_* envelope (path usable)
  kUnreachable,     // no turn gives a pre-dock and goal pose within the envelope
  kDiscontinuous,   // the approach would need a joint flip
  kBlocked,         // every transfer tried enters the keep-out zone about the target
  kInvalidInput,
};
const char* to_string(DockPathStatus s);

struct DockPath {
  std::vector<double> t_s;          // time of each waypoint from the start, increasing
  std::vector<Eigen::VectorXd> q;   // joint waypoints, q[0] = the start
  std::size_t approach_begin = 0;   // index of the pre-dock waypoint
  Eigen::Isometry3d goal = Eigen::Isometry3d::Identity();      // end dock when mated
  Eigen::Isometry3d pre_dock = Eigen::Isometry3d::Identity();  // end dock at the standoff
  double turn_rad = 0;              // mating turn chosen
  double worst_position_error_m = 0;   // over the approach waypoints
  double worst_rotation_error_rad = 0;
  bool detour = false;              // the transfer goes via the detour point
  DockPathStatus status = DockPathStatus::kInvalidInput;
  std::string message;
  bool ok() const { return status == DockPathStatus::kOk || status == DockPathStatus::kApproximate; }
  double duration_s() const { return t_s.empty() ? 0.0 : t_s.back(); }
  // Joints at time t (linear between waypoints, clamped to the ends).
  Eigen::VectorXd at(double t) const;
};

// Plans the path; `solver` must be built for `kin`. Never throws for bad
// targets: the status says what went wrong.
DockPath plan_dock_path(const world::kinematics::ChainKinematics& kin, IkSolver& solver,
                        const Eigen::VectorXd& q_now, const Eigen::Isometry3d& target_dock,
                        const DockPathOptions& options = {});

}  // namespace dock6d::skills::plan
