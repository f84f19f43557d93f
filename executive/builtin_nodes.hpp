// The executive's own node types: control nodes, decorators, subtree, and a
// few generic leaves (wait, set, increment, check, log, fail).
//
//   Registry registry;
//   register_builtin_nodes(registry);
//   register_skill_nodes(registry, robot);   // skills add theirs the same way
//
// missions/README.md documents each type's semantics; `dock6d nodes` lists
// their parameters.
#pragma once

#include "executive/registry.hpp"

namespace dock6d::exec {

void register_builtin_nodes(Registry& registry);

// Parts of register_builtin_nodes, for registries that want only some.
void register_control_nodes(Registry& registry);
void register_decorator_nodes(Registry& registry);
void register_leaf_nodes(Registry& registry);

}  // namespace dock6d::exec
