# Autonomous 6D docking (the paper's Algorithm 1, FLY-SEARCH-DOCK, with
# Algorithm 2 for the manipulation): search for the marker by turning the
# rig with the reaction wheel, centre it, locate the target dock from its
# AprilTag, plan the dock path, look again from close by and plan from that
# sighting, execute it while watching that the rig has not drifted
# (re-search when it has: lines 15-18, a reactive node), come in along the
# dock axis, latch, lift the target clear and hold it.
#
# Run: dock6d run missions/dock.yaml --scenario missions/scenarios/table1.yaml#C-2\ left --out out/dock
mission: dock
description: Search, centre, locate, plan, look again close by, plan, execute, dock, lift
tick_period_s: 0.02
max_time_s: 900
tree:
  sequence:
    # Recovery by cause (the failure codes `dock6d nodes` lists): each
    # recovery says why and the attempt runs again from the top, which
    # backs the arm out along the last path (stow), searches, centres,
    # locates and plans afresh; 3 recoveries at most (4 attempts).
    - recover:
        attempts: 3
        on:
          # The marker or tag left the view (centring, locating), or the rig
          # drifted under the transit (target_in_view): search again.
          target_lost: {log: {message: "target lost: back out and search again", level: warn}}
          check_failed: {log: {message: "the target drifted: back out and search again", level: warn}}
          # The latch missed (dock has backed out to the pre-dock pose): back
          # off along the path and try again from a fresh sighting.
          dock_miss: {log: {message: "latch missed: back off and try again", level: warn}}
          # No plan reaches the located dock: centre the marker again and
          # re-plan from a new sighting.
          ik_unreachable: {log: {message: "out of reach: re-centre and re-plan", level: warn}}
          # A module stopped answering: moving on would drive a dead arm;
          # stop here, safe (the arm holds).
          module_dead: {fail: {code: module_dead, message: "a module is dead: stopped safe"}}
          # Anything else (a stalled arm, a slow move, no marker): try again.
          failure: {log: {message: "attempt failed: try again", level: warn}}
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
    - lift: {height_m: 0.05, hold_s: 2.0}
