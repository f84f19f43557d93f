# The whole job (tools/demo's default): dock with the target in 6D, lift
# it, aggregate it into the arm (6 -> 9 DOF) and show the new reach by moving
# the new end dock to a pose the 6-DOF arm cannot reach.
#
# Run: dock6d run missions/dock_and_aggregate.yaml --out out/demo
mission: dock-and-aggregate
description: Search, centre, locate, plan, look again close by, plan, execute, dock, lift, aggregate, reach
tick_period_s: 0.02
max_time_s: 900
tree:
  sequence:
    - retry:
        attempts: 4
        child:
          sequence:
            - stow: {path: "{path}"}
            - search: {direction: 1}
            - center: {mode: jump, delta_px: 12}
            - locate: {out: coarse, samples: 6}
            - plan_dock: {target: "{coarse}", out: coarse_path, solver: fast}
            # Look again from close by, near the dock configuration (a pose
            # looking down the dock's normal at the tag, or the last transit
            # waypoint that still sees it), and plan from that sighting: the
            # arm's move out turns the rig on its pivot (the table is not
            # level, the pivot's friction is small), and the second sighting
            # is taken with the arm and the rig much as they will be at the
            # dock. (view_target stays put when every such pose is far from
            # the dock configuration.)
            - reactive_sequence:
                - target_in_view: {target: "{coarse}", delta_px: 80}
                - view_target: {target: "{coarse}", path: "{coarse_path}"}
            - locate: {out: target, samples: 8}
            - plan_dock: {target: "{target}", out: path, solver: fast}
            # The arm's swing would turn the rig on its pivot (its reaction
            # beats the pivot's static friction); the moving nodes have the
            # wheel take up the arm's momentum (balance_wheel, on by default)
            # and command the joints smoothly, so the transit goes at the
            # default speed.
            - reactive_sequence:
                - target_in_view: {target: "{target}", delta_px: 60}
                - execute: {path: "{path}"}
            # What the rig still turns on the way in carries the target
            # across the bar, unseen this close: after a miss (in contact, or
            # in the air beside a tilted dock), peck across the bar for the
            # capture envelope before giving up with dock_miss.
            - dock: {path: "{path}", search_m: 0.028}
    - lift: {height_m: 0.05, hold_s: 1.0}
    - aggregate: {reach_position_m: [0.0, 0.2, -0.37], reach_rpy_deg: [180, 0, 0]}
    - wait: {duration_s: 1.0}
