# Table I of the paper (Section V): the nine test rows C-1..C-4.
#
# Geometry (missions/worlds/default.yaml, world/data/): the table frame has z
# up and its origin under the pivot; rig angle 0 puts the arm base at
# (R, 0, H) = (0.50, 0, 0.48). The target stands on its dock B, dock A (the
# one to dock with) facing up, 0.168 m tall (its top at z = 0.168 on the
# table). The camera sits 60 mm beside the end dock (along the dock's x) and
# 20 mm behind its face; its image x runs along the orbit, so turning the rig
# centres the marker in image x (the paper's E).
#
# Where a dock can be approached: the 6-DOF SuperBot arm (pitch-roll-pitch x
# 2) reaches a pointing-down end-dock pose on a straight vertical line only
# in its pitch plane (radius 0.50 m, the dock's x along the radius); a dock
# tilted 25 deg along the orbit is reachable there too, one tilted radially
# only 60 mm inside (tilted outwards) or outside (tilted inwards) of it. The
# rows put the targets there; the rig's search and centring bring them under
# the arm along the orbit.
#
# Search poses (arm_start_deg): q = [a, 0, -a, -a, 0, a] points the end dock
# straight down over radius 0.50 m with the camera at radius 0.56 m and
# height 0.406 - 0.252 cos a; q = [a, 0, -a, -a, 180, -a] the same with the
# camera turned to the inside (radius 0.44 m).
#   near: a = 80.0 deg: camera 0.194 m over a flat target's top, end dock 0.174 m
#   far:  a = 89.3 deg: camera 0.235 m over it, end dock 0.215 m
# Near and far: the paper's docks start 25 mm and 100 mm apart; this camera
# (65 deg hfov, 60 mm beside the dock) needs about 0.135 m of standoff to
# hold the marker and the whole tag in view with the target under the dock,
# so the start gaps here are 0.174 m (near) and 0.215 m (far).
#
#   C-1: under the arm, dock normal to the end dock; near and far starts.
#   C-2: displaced half a module (84 mm) to the left or right of the end
#        effector along the orbit (the rig starts 9.6 deg off either way): the
#        rig has to turn both ways (wheel jumps up and down).
#   C-3: on a 25 deg wedge (it falls off if pushed), its dock tilted 25 deg,
#        on the reachable sphere: back = tilted towards the pivot (dock at
#        radius 0.585), front = away from it (dock at 0.415, the camera looks
#        from the inside), left/right = tilted along the orbit (radius 0.50).
#        The target stands mid-slope on a short wedge (0.10 m along the rise,
#        so its dock centre is 0.17 m over the table), its dock 0.168 sin 25 =
#        0.071 m from the wedge centre along the tilt; the slope rises along
#        the wedge's yaw.
#        Why these placements: the last module's half next to its end pitch
#        joint is 84 mm wide and ends 21 mm behind the end-dock face, so past
#        30 deg on that joint a corner of it stands beyond the face and meets
#        the target's dock plate before the docks meet. At the first C-3
#        placements (docks 0.06 m in/out, 0.199 m up) every mating pose needed
#        that joint at 37 deg; here a mating pose with 12 mm (back/front) to
#        21 mm (left/right) of clearance exists and the straight approach
#        keeps it (the planner checks every approach waypoint and refuses a
#        dock pose without clearance as ik_unreachable).
#   C-4: a placement drawn per seed from the eight rows, carried round the
#        pivot 40..320 deg away from the rig: the complete circular search
#        (default direction) before the docking.
#
# `noise: ideal` is the paper's noise-free simulation; the hardware-like table
# is `dock6d batch ... --noise hardware_like`.
defaults:
  noise: ideal
  runs: 10
  rig_start_deg: 3.0
  time_limit_s: 240
  arm_start_deg: [89.3, 0, -89.3, -89.3, 0, 89.3]

scenarios:
  - name: C-1 near
    category: C-1
    setting: near
    target: {position_m: [0.50, 0.0, 0.0], rpy_deg: [0, 0, 90]}
    arm_start_deg: [80.0, 0, -80.0, -80.0, 0, 80.0]
    seed: 1001
  - name: C-1 far
    category: C-1
    setting: far
    target: {position_m: [0.50, 0.0, 0.0], rpy_deg: [0, 0, 90]}
    seed: 2001
  - name: C-2 left
    category: C-2
    setting: left
    target: {position_m: [0.50, 0.0, 0.0], rpy_deg: [0, 0, 90]}
    rig_start_deg: 9.6
    seed: 3001
  - name: C-2 right
    category: C-2
    setting: right
    target: {position_m: [0.50, 0.0, 0.0], rpy_deg: [0, 0, 90]}
    rig_start_deg: -9.6
    seed: 4001
  - name: C-3 back
    category: C-3
    setting: back
    target: {position_m: [0.656, 0.0, 0.0], rpy_deg: [0, 0, 0]}
    on_wedge: true
    wedge_angle_deg: 25
    wedge_footprint_m: [0.10, 0.16]
    seed: 5001
  - name: C-3 front
    category: C-3
    setting: front
    target: {position_m: [0.344, 0.0, 0.0], rpy_deg: [0, 0, 180]}
    on_wedge: true
    wedge_angle_deg: 25
    wedge_footprint_m: [0.10, 0.16]
    arm_start_deg: [89.3, 0, -89.3, -89.3, 180, -89.3]
    seed: 6001
  - name: C-3 left
    category: C-3
    setting: left
    target: {position_m: [0.50, -0.071, 0.0], rpy_deg: [0, 0, -90]}
    on_wedge: true
    wedge_angle_deg: 25
    wedge_footprint_m: [0.10, 0.16]
    seed: 7001
  - name: C-3 right
    category: C-3
    setting: right
    target: {position_m: [0.50, 0.071, 0.0], rpy_deg: [0, 0, 90]}
    on_wedge: true
    wedge_angle_deg: 25
    wedge_footprint_m: [0.10, 0.16]
    seed: 8001
  - name: C-4
    category: C-4
    setting: "*"
    random_from: [C-1 near, C-1 far, C-2 left, C-2 right, C-3 back, C-3 front, C-3 left, C-3 right]
    random_rig_offset_deg: [40, 320]
    time_limit_s: 480
    seed: 9001
