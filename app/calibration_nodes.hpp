// The calibration solve as a mission node: `solve_calibration` takes the
// views record_calibration_views left on the blackboard, writes them as a
// dataset folder (calibration/README.md's format) into the run's --out
// folder, solves the chain calibration on that dataset as `dock6d calibrate
// chain` would (calibration/chain_calibration.hpp) and writes
// calibration.yaml beside it.
//
// Why here: the node needs the executive (a node), calibration/ (the solve)
// and the run's output folder; calibration/ may not include executive/ and
// skills/ do not include calibration/ (tests/architecture), and app/ ties
// the layers together. The board it solves with is the board's data sheet
// (its printed layout, as the target's data sheet gives its tag), not where
// the world placed it.
#pragma once

#include <optional>
#include <string>

#include "calibration/dataset.hpp"
#include "executive/registry.hpp"
#include "skills/skill_context.hpp"

namespace dock6d::tools {

// What the run gives the calibration nodes. Must outlive the trees built
// from a registry it was registered with.
struct CalibrationRunContext {
  std::string out_dir;                      // the run's --out folder (empty: none)
  std::optional<calibration::Board> board;  // the board's layout (none: the world has no board)
};

// Registers solve_calibration, bound to `skills` (the robot) and `run`.
void register_calibration_nodes(exec::Registry& registry, skills::SkillContext& skills,
                                CalibrationRunContext& run);

// A context for registries that only declare (validate, nodes, tree).
CalibrationRunContext& unbound_calibration_context();

}  // namespace dock6d::tools
