// The skill node types of dock6d, registered in one call next to the
// executive's built-in ones:
//
//   exec::Registry registry;
//   exec::register_builtin_nodes(registry);
//   skills::SkillContext context;                 // bind(robot, target) before ticking
//   skills::register_skill_nodes(registry, context);
//
// Leaves, each in its own file skills/nodes/<name>_node.cpp with its Options
// and its declaration (skills/nodes/node_declaration.hpp; `dock6d nodes`
// lists them):
//   search          Algorithm 1 lines 12-14: turn the rig until the marker is seen
//   center          Algorithm 1 lines 2-11 (mode jump) or the paper's sim PD (mode pd)
//   target_in_view  condition: the marker where the located target says it should be
//   locate          target dock pose in the arm-base frame from tag + calibration + FK
//   plan_dock       dock poses and path by a named IK solver (fast, pso, pso_paper)
//   execute         follows the path's transit to the pre-dock pose
//   dock            final approach along the dock axis, latch, verify (dock_miss)
//   lift            lifts the target clear of the table and holds it
//   aggregate       makes the docked module part of the arm, moves the new end dock
//                   to a pose the shorter arm could not reach
//   stow            returns the arm to its search pose
//   hold_arm        keeps the arm where it is (RUNNING until halted or hold_s)
//
// Typed failure codes (missions recover by cause): target_lost, not_centred,
// ik_unreachable, dock_miss, lift_failed, timeout (and aggregate_failed,
// no_clear_view).
#pragma once

#include "executive/registry.hpp"
#include "skills/skill_context.hpp"

namespace dock6d::skills {

namespace codes {
inline constexpr const char* kTargetLost = "target_lost";
inline constexpr const char* kNotCentred = "not_centred";
inline constexpr const char* kIkUnreachable = "ik_unreachable";
inline constexpr const char* kDockMiss = "dock_miss";
inline constexpr const char* kLiftFailed = "lift_failed";
inline constexpr const char* kTimeout = "timeout";
inline constexpr const char* kAggregateFailed = "aggregate_failed";
inline constexpr const char* kArmStalled = "arm_stalled";
inline constexpr const char* kMarkerNotFound = "marker_not_found";
inline constexpr const char* kModuleDead = "module_dead";
inline constexpr const char* kNoClearView = "no_clear_view";
}  // namespace codes

// `context` must outlive every tree built from the registry.
void register_skill_nodes(exec::Registry& registry, SkillContext& context);

// A context for registries that only declare (validate, nodes, tree).
SkillContext& unbound_skill_context();

}  // namespace dock6d::skills
