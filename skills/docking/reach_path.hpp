// The aggregated arm's reach: a joint-space move of the longer chain (the
// carried module now one of its modules) from where it holds the module to
// a goal pose of the new end dock, planned with that chain's model so that
// what the arm cannot do is refused at planning, not found as a stall.
//
//   auto path = plan_reach_path(kin, chain, *ik, reach_pose, q_now, {}, &why, proposed);
//   if (!path) fail(ik_unreachable, why);
//
// A move the caller proposes (the aggregate node: the end dock's Cartesian
// line from here) is taken as it is, at the caller's speed, when it keeps
// the limits below and ends clear of a roll's wrap. Otherwise goal
// configurations: a fast solver on the chain with its joint ranges
// narrowed to usable ones (limit_margin_rad inside the stops, a roll
// wrap_margin_rad from +-pi, the joints either side of a carried module's
// latched dock no further than they turn free), from the current joints
// and from a fixed, seeded set of starts. Each is taken only if the
// straight joint-space line to it keeps, at every waypoint,
//   - every joint's static gravity torque (the chain's link masses and
//     centres of mass, gravity along the arm base's -z) under
//     torque_margin of the joint's max_torque_nm: a servo at its limit lags
//     and the move stalls;
//   - every collision box above the floor: no lower than the lowest box
//     corner at the start (the carried module has just been lifted off its
//     support, which is below it) less floor_margin_m; the table and a
//     wedge are below that;
//   - every box of the modules past the first below the rig's bar: under
//     the arm base by bar_clearance_m;
//   - the carried modules' boxes (ReachPathOptions::first_carried_module
//     on) clear of the arm's own boxes but the one they are latched to: a
//     pitch joint next to the latched docks turned past about 27 deg
//     presses one module's dock plate into the other's body (C-3 left,
//     ideal, jittered seed 20601: joints 5 and 6 held at 30 deg): no
//     waypoint turns such a joint beyond its free turn (or, if it starts
//     beyond, further than at the start), nor adds a box contact;
// and a goal clear of a roll's +-pi wrap; the nearest such goal (max joint
// distance) wins, at half speed where the gravity load is high.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "skills/plan/ik_solver.hpp"
#include "world/kinematics/chain_kinematics.hpp"
#include "world/model/chain.hpp"

namespace dock6d::skills::docking {

struct ReachPathOptions {
  double max_position_error_m = 0.002;          // goal IK residual accepted
  double max_angle_error_rad = 2 * M_PI / 180;  // and its rotation
  int seeds = 32;                               // seeded starts besides the current joints
  std::uint64_t seed = 7;                       // of those starts
  double step_rad = 0.03;                       // waypoint spacing (largest joint)
  double torque_margin = 0.88;                  // of each joint's max_torque_nm
  double floor_margin_m = 0.02;                 // below the lowest corner at the start
  double bar_clearance_m = 0.03;                // boxes past the first module under the base
  // Modules from this one on were carried in (aggregated); their boxes are
  // kept self_clearance_m clear of the arm's other boxes (-1: not checked).
  int first_carried_module = -1;
  double self_clearance_m = 0.002;
  // Goal joints stay this far inside their limits, and a joint that turns
  // all the way round this far from +-pi (its encoder wraps there and the
  // move would chase 2 pi: C-3 left, hardware_like, jittered seed 20602).
  double limit_margin_rad = 3 * M_PI / 180;
  double wrap_margin_rad = 5 * M_PI / 180;
  double speed_rad_s = 0.3;  // the move's speed at a light load
  // Above this fraction of a joint's limit the speed is halved (a servo
  // near its torque limit has little left to accelerate the load).
  double slow_torque_ratio = 0.6;
};

struct ReachPath {
  std::vector<Eigen::VectorXd> waypoints;  // after the current joints, the goal last
  Eigen::VectorXd goal;
  double position_error_m = 0;
  double rotation_error_rad = 0;
  double worst_torque_ratio = 0;  // largest |gravity torque| / limit along the path
  double speed_rad_s = 0;         // to move at
  bool proposed = false;          // the caller's proposed move (not a searched goal)
};

// Static gravity torque on every joint at q (N m, about the joint's axis),
// from the chain model's link masses and centres of mass; gravity along
// -z of the arm-base frame at g_m_s2.
Eigen::VectorXd gravity_torques(const world::kinematics::ChainKinematics& kin,
                                const world::model::Chain& chain, const Eigen::VectorXd& q,
                                double g_m_s2 = 9.81);
// max_k |gravity_torques(q)_k| / max_torque_nm_k.
double gravity_torque_ratio(const world::kinematics::ChainKinematics& kin,
                            const world::model::Chain& chain, const Eigen::VectorXd& q);
// How many pairs of boxes of a carried module (first_carried_module on) and
// of the arm's modules before it overlap at q, each box grown by margin_m;
// boxes of consecutive links (joined by a joint or a latched dock) are not
// counted.
int carried_module_contacts(const world::kinematics::ChainKinematics& kin,
                            const world::model::Chain& chain, const Eigen::VectorXd& q,
                            int first_carried_module, double margin_m);
// The lowest and highest z (arm-base frame) of the collision boxes of the
// modules from `first_module` on, at q.
Eigen::Vector2d box_z_range(const world::kinematics::ChainKinematics& kin,
                            const world::model::Chain& chain, const Eigen::VectorXd& q,
                            int first_module = 0);

// Plans the reach (see the top of this file). `preferred` (may be empty):
// a move the caller proposes (waypoints after q_now, ending at a goal that
// reaches the pose), taken as it is when it keeps the limits above; only
// otherwise are the seeded goals searched. nullopt with *why_not when no
// goal configuration reaches the pose, or none is reachable within the
// limits above (the reason names the binding one). `solver` (on `kin`)
// measures the proposed move's residual; the searched goals come from a
// fast solver of the narrowed chain.
std::optional<ReachPath> plan_reach_path(const world::kinematics::ChainKinematics& kin,
                                         const world::model::Chain& chain, plan::IkSolver& solver,
                                         const Eigen::Isometry3d& reach,
                                         const Eigen::VectorXd& q_now,
                                         const ReachPathOptions& options, std::string* why_not,
                                         const std::vector<Eigen::VectorXd>& preferred = {});

}  // namespace dock6d::skills::docking
