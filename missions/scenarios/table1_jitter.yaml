# Table I's nine rows (table1.yaml, whose comments give each row's geometry)
# with the placement varied per seed: the target moved up to 12 mm in table
# x and y and turned up to 6 deg about the vertical (a wedge with it), the
# rig started up to 2.5 deg off its row's start. Each row's seed is
# 20001 + 100 * (its index), development seeds (held-out seeds are 100001
# and up); `runs: 3` gives seed, seed + 1, seed + 2.
#
#   dock6d batch missions/dock_and_aggregate.yaml \
#     --scenarios missions/scenarios/table1_jitter.yaml --jobs 1 [--noise hardware_like]
defaults:
  jitter: {position_m: 0.012, yaw_deg: 6, rig_start_deg: 2.5}
  noise: ideal
  runs: 3
  rig_start_deg: 3.0
  time_limit_s: 240
  arm_start_deg: [89.3, 0, -89.3, -89.3, 0, 89.3]

scenarios:
  - name: C-1 near
    category: C-1
    setting: near
    target: {position_m: [0.50, 0.0, 0.0], rpy_deg: [0, 0, 90]}
    arm_start_deg: [80.0, 0, -80.0, -80.0, 0, 80.0]
    seed: 20001
  - name: C-1 far
    category: C-1
    setting: far
    target: {position_m: [0.50, 0.0, 0.0], rpy_deg: [0, 0, 90]}
    seed: 20101
  - name: C-2 left
    category: C-2
    setting: left
    target: {position_m: [0.50, 0.0, 0.0], rpy_deg: [0, 0, 90]}
    rig_start_deg: 9.6
    seed: 20201
  - name: C-2 right
    category: C-2
    setting: right
    target: {position_m: [0.50, 0.0, 0.0], rpy_deg: [0, 0, 90]}
    rig_start_deg: -9.6
    seed: 20301
  - name: C-3 back
    category: C-3
    setting: back
    target: {position_m: [0.656, 0.0, 0.0], rpy_deg: [0, 0, 0]}
    on_wedge: true
    wedge_angle_deg: 25
    wedge_footprint_m: [0.10, 0.16]
    seed: 20401
  - name: C-3 front
    category: C-3
    setting: front
    target: {position_m: [0.344, 0.0, 0.0], rpy_deg: [0, 0, 180]}
    on_wedge: true
    wedge_angle_deg: 25
    wedge_footprint_m: [0.10, 0.16]
    arm_start_deg: [89.3, 0, -89.3, -89.3, 180, -89.3]
    seed: 20501
  - name: C-3 left
    category: C-3
    setting: left
    target: {position_m: [0.50, -0.071, 0.0], rpy_deg: [0, 0, -90]}
    on_wedge: true
    wedge_angle_deg: 25
    wedge_footprint_m: [0.10, 0.16]
    seed: 20601
  - name: C-3 right
    category: C-3
    setting: right
    target: {position_m: [0.50, 0.071, 0.0], rpy_deg: [0, 0, 90]}
    on_wedge: true
    wedge_angle_deg: 25
    wedge_footprint_m: [0.10, 0.16]
    seed: 20701
  - name: C-4
    category: C-4
    setting: "*"
    random_from: [C-1 near, C-1 far, C-2 left, C-2 right, C-3 back, C-3 front, C-3 left, C-3 right]
    random_rig_offset_deg: [40, 320]
    time_limit_s: 480
    seed: 20801
