// `dock6d run` for missions that drive the robot: builds the ODE world from
// the world file and the scenario, binds the skills to it, ticks the tree on
// the robot's clock, judges the run from ground truth (evaluator) and writes
// summary.json, trace.jsonl, telemetry.csv and tree.txt (DESIGN.md section 4).
// With a calibration file the skills see the robot through it
// (CalibratedRobot); a robot with build errors, or a calibrated run, gets
// `calibration_error` in summary.json (evaluator.hpp: what the skills were
// given against the drawn build).
//
// Defaults (so that `dock6d run missions/dock_and_aggregate.yaml` works from
// any folder, with the mission anywhere): the world is
// <data>/worlds/default.yaml, the scenario <data>/scenarios/table1.yaml#C-1
// near, where <data> is provenance.hpp's data_dir() (the installed or the
// source missions/ folder, not the mission's folder).
//
// A run that fails, throws or is interrupted (SIGINT/SIGTERM, held by an
// InterruptGuard while the tree runs) still writes its summary: status
// failure (interrupted) or error.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "app/calibration_nodes.hpp"
#include "app/safety_envelope.hpp"
#include "app/scenario.hpp"
#include "executive/registry.hpp"
#include "executive/tree.hpp"
#include "skills/skill_context.hpp"
#include "world/sim/world_options.hpp"

namespace dock6d::tools {

struct MissionRunOptions {
  std::string mission;
  std::string world;                  // empty: the default in data_dir()
  std::string scenario;               // S.yaml or S.yaml#NAME; empty: the default
  std::optional<std::uint64_t> seed;  // overrides the scenario's
  std::string noise;                  // overrides the scenario's noise profile
  std::string faults;                 // fault file (missions/faults/)
  // calibration.yaml of `dock6d calibrate`: the skills see the robot through
  // it (app/calibrated_robot.hpp); empty: the nominal camera and chain.
  std::string calibration;
  std::string out;     // results folder (empty: none written)
  bool video = false;  // out/video.mp4
  bool quiet = false;
  double telemetry_period_s = 0.05;
  // Overrides the world file's build_seed (the robot's build errors).
  std::optional<std::uint64_t> build_seed;
};

// The registry `dock6d run` uses: built-in nodes, skill nodes bound to
// `context` and the calibration nodes (app/calibration_nodes.hpp) bound to
// it and `calibration`.
exec::Registry make_robot_registry(
    skills::SkillContext& context,
    CalibrationRunContext& calibration = unbound_calibration_context());

// Declares the safety envelope's limits (app/safety_envelope.hpp) as the
// names a mission may set under `safety:`, with their defaults.
void register_safety_limits(exec::Registry& registry);
// The limits a loaded mission sets, the defaults for the rest.
// `base`: the robot's own (a hardware file's `safety:`), under the mission's.
SafetyLimits safety_limits_of(const exec::Tree& tree, SafetyLimits base = {});

// True if the mission file names any skill node type (then it needs the
// robot world). Unreadable files answer false (the loader reports them).
bool mission_uses_robot(const std::string& mission_path);

// Runs it; returns the exit code (0 success, 1 failure, 2 bad input or error).
int run_robot_mission(const MissionRunOptions& options);

// The target's data sheet (where its tag and marker are printed), from the
// world's target module.
skills::TargetModuleInfo target_info(const world::sim::TargetModuleOptions& target);
// Applies the scenario (resolved for the seed) to the world options; the
// noise profile `noise_override` (when not empty) replaces the scenario's.
void apply_scenario(world::sim::WorldOptions& options, const ResolvedScenario& resolved,
                    const std::string& noise_override, const std::string& scenario_file);

// The calibration board's data sheet (its printed layout) from the world's
// calibration_board (none without one).
std::optional<calibration::Board> calibration_board(const world::sim::WorldOptions& world);

// The default world and scenario (the same for every mission file).
std::string default_world_for(const std::string& mission_path);
std::string default_scenario_for(const std::string& mission_path);

}  // namespace dock6d::tools
