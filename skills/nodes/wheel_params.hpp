// The wheel limits that search and center take (control::WheelLimits),
// declared once for both.
#pragma once

#include "skills/control/wheel_control.hpp"
#include "skills/nodes/node_declaration.hpp"

namespace dock6d::skills::nodes {

// For Declaration::with: declares v_min_rad_s, v_max_rad_s and
// ramp_rate_rad_s2, bound to the members of wheel(options) (a member
// pointer or a member(...) path into Options).
template <class Options, class Field>
auto wheel_limits(Field wheel) {
  return [wheel](auto& d) {
    const auto at = [wheel](double control::WheelLimits::*m) {
      return member_of<Options>(wheel, m);
    };
    d.param("v_min_rad_s", at(&control::WheelLimits::v_min_rad_s),
            "wheel base speed every move starts from and returns to", at_least(0))
        .param("v_max_rad_s", at(&control::WheelLimits::v_max_rad_s),
               "highest wheel speed (the search jumps here)", above(0))
        .param("ramp_rate_rad_s2", at(&control::WheelLimits::ramp_rate_rad_s2),
               "gentle ramp: slow enough that friction holds the rig", above(0));
  };
}

}  // namespace dock6d::skills::nodes
