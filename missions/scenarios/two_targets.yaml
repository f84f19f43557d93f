# Two target modules (issue 20's second module) for
# missions/dock_aggregate_twice.yaml: each row lists its modules with their
# own tag ids (`targets:`; the first is the one at the rig's start, the
# second is found by searching on with the grown arm). Use with the
# two-target world (its constants are the default world's):
#
#   dock6d batch missions/dock_aggregate_twice.yaml --scenarios missions/scenarios/two_targets.yaml
#
# (the mission's `--world` default is missions/worlds/default.yaml: the
# rows' `targets:` lists make it a two-target world.)
scenarios:
  - name: twice near
    category: twice
    targets:
      - {tag_id: 0, position_m: [0.50, 0.00, 0.0], rpy_deg: [0, 0, 0]}
      - {tag_id: 1, position_m: [0.354, -0.354, 0.0], rpy_deg: [0, 0, -45]}
    rig_start_deg: 3.0
    noise: ideal
    runs: 10
    seed: 1
    time_limit_s: 1800
  # The first module and the rig's start varied per seed (the second stays).
  - name: twice jitter
    category: twice
    targets:
      - {tag_id: 0, position_m: [0.50, 0.00, 0.0], rpy_deg: [0, 0, 0]}
      - {tag_id: 1, position_m: [0.354, -0.354, 0.0], rpy_deg: [0, 0, -45]}
    rig_start_deg: 3.0
    jitter: {position_m: 0.008, yaw_deg: 4, rig_start_deg: 1.5}
    noise: ideal
    runs: 10
    seed: 21
    time_limit_s: 1800
