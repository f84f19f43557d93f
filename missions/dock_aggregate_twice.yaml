# Two modules (issue 20): dock with the first target module and aggregate it
# (6 -> 9 DOF), search for the next module with the 9-DOF arm, dock with it
# and aggregate it too (9 -> 12 DOF), then move the 12-DOF arm to a reach
# pose (one its planner accepts; see the note at the end of the tree). Needs a world with two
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
    # 6 -> 9 DOF; then, instead of a reach, the 9-DOF arm's search pose.
    # The camera stays on the arm's own end module (module 2), so the new
    # module hangs along its line of sight: with the first six joints as the
    # 6-DOF search pose it covers the table under the arm base in the image
    # and hangs below the next target's top. This pose (found offline with
    # the skills' own models for seed 1's lifted configuration:
    # self-occlusion prediction, the reach planner's limits) looks at the
    # table under the arm base 58 deg from vertical from 0.24 m, the new
    # module's boxes 4 cm above a target's top, at 50 % of a joint's torque
    # limit. The way there is through the via pose (7 mm inside the
    # planner's floor limit from seed 1's lifted joints, ideal and
    # hardware_like), checked by the reach
    # planner with the grown chain; a planner goal that would move the
    # camera is refused (ik_unreachable). stow returns here from now on.
    - aggregate:
        search_pose_deg: [-89, -10, 87, 64, 102, 17, -20, 0, 0]
        search_via_deg: [-23, -75, -75, 52, -10, -2, -20, 0, 0]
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
    # 9 -> 12 DOF, and a reach: 0.43 m from the arm base, facing down, at
    # 81 % of a joint's torque limit. The 9-DOF arm reaches this pose too:
    # every pose tried that the 9-DOF arm does not reach (0.40-0.60 m out
    # and 0.25-0.40 m down, or 0.10-0.35 m out and 0.15-0.42 m down; four
    # directions; facing down, up or sideways) the planner refuses, mostly
    # for the load of four modules on 2.5 N m servos (docs/results.md, "Two
    # modules").
    - aggregate: {reach_position_m: [0.0, -0.20, -0.38], reach_rpy_deg: [180, 0, 0]}
    - wait: {duration_s: 1.0}
