# The whole job (tools/demo's default): dock with the target in 6D, lift
# it, aggregate it into the arm (6 -> 9 DOF) and show the new reach by moving
# the new end dock to a pose the 6-DOF arm cannot reach.
#
# Run: dock6d run missions/dock_and_aggregate.yaml --out out/demo
mission: dock-and-aggregate
description: Search, centre, locate, plan, execute, dock, lift, aggregate, reach
tick_period_s: 0.02
max_time_s: 900
tree:
  sequence:
    - retry:
        attempts: 4
        child:
          sequence:
            - stow: {}
            - search: {direction: 1}
            - center: {mode: jump, delta_px: 12}
            - locate: {out: target, samples: 6}
            - plan_dock: {target: "{target}", out: path, solver: fast}
            - reactive_sequence:
                - target_in_view: {target: "{target}", delta_px: 30}
                - execute: {path: "{path}"}
            # The rig turns on its pivot while the arm moves (under gear play
            # it slips its friction) and carries the target across the bar,
            # unseen this close: on a miss in contact, peck across the bar for
            # the capture envelope before giving up with dock_miss.
            - dock: {path: "{path}", search_m: 0.028}
    - lift: {height_m: 0.05, hold_s: 1.0}
    - aggregate: {reach_position_m: [0.0, 0.2, -0.37], reach_rpy_deg: [180, 0, 0]}
    - wait: {duration_s: 1.0}
