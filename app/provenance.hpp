// How a run was made, for the results files (docs/outputs.md): the build
// (version, git commit, build type), a hash of the mission's tree, the
// noise profile's terms, and the data folder that `dock6d run`'s default
// world and scenario come from.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "app/results.hpp"
#include "executive/node.hpp"
#include "world/sim/world_options.hpp"

namespace dock6d::tools {

struct BuildInfo {
  std::string version;     // project(VERSION) in CMakeLists.txt, e.g. "0.1"
  std::string git_commit;  // 12 hex digits at configure time; "unknown" outside git
  std::string build_type;  // CMAKE_BUILD_TYPE, e.g. "Release"
};
const BuildInfo& build_info();

// "dock6d 0.1 (commit 1bddeda5c3f2, Release)": what `dock6d --version` prints.
std::string version_line();

// Writes build_info() into a run's summary (dock6d_version, git_commit, build_type).
void stamp_build(RunSummary& summary);

// The data folder (mission, world, scenario and fault files): an installed
// <prefix>/share/dock6d/missions next to the executable's <prefix>/bin when
// there is one, else the source tree's missions/ (the build's source folder).
std::string data_dir();

// A hash of a loaded tree: FNV-1a 64 of its ASCII rendering before the first
// tick (every node's path, type and parameters, subtrees included), as 16
// hex digits. The same file loaded twice gives the same hash; any edit to the
// tree (not to comments) changes it.
std::string tree_hash(const exec::Node& root);

// A noise profile's terms by name, in declaration order (name excluded).
std::vector<std::pair<std::string, double>> noise_terms(const world::sim::NoiseProfile& n);

}  // namespace dock6d::tools
