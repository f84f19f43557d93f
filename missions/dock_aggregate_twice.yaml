# Two modules (issue 20): dock with the first target module and aggregate it
# (6 -> 9 DOF), search for the next module with the 9-DOF arm, dock with it
# and aggregate it too (9 -> 12 DOF), then show the 12-DOF arm's reach: a
# pose neither the 6-DOF nor the 9-DOF arm reaches. Needs a world with two
# targets (a `targets:` list), each module with its own tag: the skills look
# for the tag that select_target names.
#
# Run: dock6d run missions/dock_aggregate_twice.yaml --world missions/worlds/two_targets.yaml --out out/twice
mission: dock-aggregate-twice
description: Dock and aggregate the module with tag 0, then the module with tag 1, then reach
tick_period_s: 0.02
max_time_s: 1800
tree:
  sequence:
    # --- the first module (tag 0), as missions/dock_and_aggregate.yaml ---
    - select_target: {tag_id: 0}
    - recover:
        attempts: 3
        on:
          target_lost: {log: {message: "target lost: back out and search again", level: warn}}
          check_failed: {log: {message: "the target drifted: back out and search again", level: warn}}
          dock_miss: {log: {message: "latch missed: back off and try again", level: warn}}
          ik_unreachable: {log: {message: "out of reach: re-centre and re-plan", level: warn}}
          module_dead: {fail: {code: module_dead, message: "a module is dead: stopped safe"}}
          failure: {log: {message: "attempt failed: try again", level: warn}}
        child:
          sequence:
            - stow: {path: "{path}"}
            - search: {direction: 1}
            - center: {mode: jump, delta_px: 12}
            - locate: {out: coarse, samples: 6}
            - plan_dock: {target: "{coarse}", out: coarse_path, solver: fast}
            - reactive_sequence:
                - target_in_view: {target: "{coarse}", delta_px: 80}
                - view_target: {target: "{coarse}", path: "{coarse_path}"}
            - locate: {out: target, samples: 8}
            - plan_dock: {target: "{target}", out: path, solver: fast}
            - reactive_sequence:
                - target_in_view: {target: "{target}", delta_px: 60}
                - execute: {path: "{path}"}
            - dock: {path: "{path}", search_m: 0.028}
    - lift: {height_m: 0.05, hold_s: 1.0}
    # 6 -> 9 DOF; then, instead of a reach, the 9-DOF arm's search pose: the
    # first six joints as at the start (the camera, on the arm's own end
    # module, looks down), the new module bent aside at its far pitch joint
    # (the pitch next to the latched docks turns only about 27 deg free).
    # The way there: back up the dock path's approach, the first joints,
    # then the new module's joints, checked by the reach planner with the
    # grown chain (else its own goal for the same end-dock pose). stow
    # returns here from now on.
    - aggregate:
        search_pose_deg: [-89, -10, 87, 64, 102, 17, -20, 0, 0]
        search_via_deg: [-6, 88, -31, -26, -128, -17, -22, 91, -18]
    # --- the second module (tag 1), found and docked by the 9-DOF arm ---
    - select_target: {tag_id: 1}
    - recover:
        attempts: 3
        on:
          target_lost: {log: {message: "target lost: back out and search again", level: warn}}
          check_failed: {log: {message: "the target drifted: back out and search again", level: warn}}
          dock_miss: {log: {message: "latch missed: back off and try again", level: warn}}
          ik_unreachable: {log: {message: "out of reach: re-centre and re-plan", level: warn}}
          module_dead: {fail: {code: module_dead, message: "a module is dead: stopped safe"}}
          failure: {log: {message: "attempt failed: try again", level: warn}}
        child:
          sequence:
            - stow: {path: "{path2}"}
            - search: {direction: 1}
            - center: {mode: jump, delta_px: 12}
            - locate: {out: coarse2, samples: 6}
            - plan_dock: {target: "{coarse2}", out: path2, solver: fast}
            - execute: {path: "{path2}"}
            - dock: {path: "{path2}", search_m: 0.028}
    - lift: {height_m: 0.05, hold_s: 1.0}
    # 9 -> 12 DOF, and the reach: 0.60 m from the arm base, past the 9-DOF
    # arm's 0.52 m (three modules of 0.168 m and the bracket).
    - aggregate: {reach_position_m: [0.0, -0.20, -0.38], reach_rpy_deg: [180, 0, 0]}
    - wait: {duration_s: 1.0}
