# Autonomous 6D docking (the paper's Algorithm 1, FLY-SEARCH-DOCK, with
# Algorithm 2 for the manipulation): search for the marker by turning the
# rig with the reaction wheel, centre it, locate the target dock from its
# AprilTag, plan the dock path, execute it while watching that the rig has
# not drifted (re-search when it has: lines 15-18, a reactive node), come in
# along the dock axis, latch, lift the target clear and hold it.
#
# Run: dock6d run missions/dock.yaml --scenario missions/scenarios/table1.yaml#C-2\ left --out out/dock
mission: dock
description: Search, centre, locate, plan, execute, dock, lift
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
    - lift: {height_m: 0.05, hold_s: 2.0}
