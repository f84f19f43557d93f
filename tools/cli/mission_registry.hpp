// The node types the dock6d command knows: one place for `validate`,
// `tree`, `nodes` and `run` to get them. Skills add their registration call
// in make_mission_registry() (tools/cli/nodes.cpp).
#pragma once

#include "executive/registry.hpp"

namespace dock6d::cli {

exec::Registry make_mission_registry();

}  // namespace dock6d::cli
