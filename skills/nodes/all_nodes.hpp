// The declaration of every skill node type (skills/nodes/node_declaration.hpp),
// each in the file of its node: search_node() in skills/nodes/search_node.cpp,
// and so on. register_skill_nodes (skills/skill_nodes.hpp) registers them all.
#pragma once

#include <vector>

#include "skills/nodes/node_declaration.hpp"

namespace dock6d::skills::nodes {

const NodeDeclaration& search_node();
const NodeDeclaration& center_node();
const NodeDeclaration& target_in_view_node();
const NodeDeclaration& locate_node();
const NodeDeclaration& plan_dock_node();
const NodeDeclaration& execute_node();
const NodeDeclaration& view_target_node();
const NodeDeclaration& dock_node();
const NodeDeclaration& lift_node();
const NodeDeclaration& aggregate_node();
const NodeDeclaration& stow_node();
const NodeDeclaration& record_calibration_views_node();
const NodeDeclaration& select_target_node();

// All of the above.
std::vector<const NodeDeclaration*> all_nodes();

}  // namespace dock6d::skills::nodes
