// A move of the arm along waypoints as execute and view_target make it:
// the follower's speed and stall limit and the node's timeout, with their
// defaults and meanings given once for both.
#pragma once

#include <string>

#include "skills/control/waypoint_follower.hpp"
#include "skills/nodes/node_declaration.hpp"

namespace dock6d::skills::nodes {

struct ArmMove {
  double speed_rad_s = 0.3;  // the largest joint's
  double stall_s = 4.0;      // no progress this long: arm_stalled
  double timeout_s = 60;     // the whole move this long: timeout

  // The follower's options for the move (arrived within 0.008 rad).
  control::WaypointFollower::Options follower() const {
    return {.speed_rad_s = speed_rad_s, .position_tol_rad = 0.008, .stall_s = stall_s};
  }
};

// For Declaration::with: declares speed_rad_s (meaning `speed_meaning`),
// stall_s and timeout_s, bound to the members of move(options) (a member
// pointer or a member(...) path into Options).
template <class Options, class Field>
auto arm_move(Field move, std::string speed_meaning) {
  return [move, speed_meaning](auto& d) {
    d.param("speed_rad_s", member_of<Options>(move, &ArmMove::speed_rad_s), speed_meaning, above(0))
        .param("stall_s", member_of<Options>(move, &ArmMove::stall_s),
               "fail with arm_stalled after this long without progress", above(0))
        .param("timeout_s", member_of<Options>(move, &ArmMove::timeout_s),
               "fail with timeout after this long", above(0));
  };
}

}  // namespace dock6d::skills::nodes
