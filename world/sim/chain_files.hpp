// The arm chain and target module named by a world file, loaded with the
// model loader (world/model/chain_io.hpp); its errors become WorldFileError.
#pragma once

#include <string>

#include "world/model/chain.hpp"

namespace dock6d::world::sim {

model::Chain load_arm_chain(const std::string& path);
model::ModuleSpec load_target_module(const std::string& path);

}  // namespace dock6d::world::sim
