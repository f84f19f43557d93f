// The list of every skill node type's declaration; see all_nodes.hpp.
#include "skills/nodes/all_nodes.hpp"

namespace dock6d::skills::nodes {

std::vector<const NodeDeclaration*> all_nodes() {
  return {&search_node(),       &center_node(),    &target_in_view_node(),
          &locate_node(),       &plan_dock_node(), &execute_node(),
          &view_target_node(),  &dock_node(),      &lift_node(),
          &aggregate_node(),    &stow_node(),      &record_calibration_views_node(),
          &select_target_node()};
}

}  // namespace dock6d::skills::nodes
