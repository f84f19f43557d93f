// The world of C-1 near (table1_jitter.yaml, seed 20001, ideal) with the rig
// and the arm as they were at the first locate of `dock6d run
// missions/dock.yaml ... --seed 20001 --noise hardware_like` (telemetry.csv
// at t = 25 s): the marker centred, the tag's lower edge out of the image and
// behind the arm's end module. The locate tests' shared scene
// (self_occlusion_test, view_choice_test).
#pragma once

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "app/scenario.hpp"
#include "world/sim/sim_world.hpp"
#include "world/sim/world_options.hpp"

namespace dock6d::testing {

// The arm's joints at that locate (rad).
inline const std::vector<double> kNearLocateJointsRad = {1.39212,  0.0, -1.39212,
                                                         -1.39212, 0.0, 1.39697};

// That world with the arm at `q_rad` instead, 0.2 s after its start.
inline std::unique_ptr<world::sim::SimWorld> near_world_at_locate(
    const std::vector<double>& q_rad = kNearLocateJointsRad) {
  const std::string src = DOCK6D_SOURCE_DIR;
  world::sim::WorldOptions opt =
      world::sim::load_world_options(src + "/missions/worlds/default.yaml");
  const tools::ScenarioFile file =
      tools::load_scenario_file(src + "/missions/scenarios/table1_jitter.yaml");
  tools::apply_scenario(opt, tools::resolve_scenario(file, *file.find("C-1 near"), 20001), "ideal",
                        file.path);
  opt.rig_start_deg = -0.068585 * 180 / M_PI;
  opt.arm.initial_joints_deg.clear();
  for (double q : q_rad) opt.arm.initial_joints_deg.push_back(q * 180 / M_PI);
  auto world = world::sim::SimWorld::create(opt);
  world->wait(0.2);
  return world;
}

}  // namespace dock6d::testing
