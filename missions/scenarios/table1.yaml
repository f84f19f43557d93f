# Table I of the paper (Section V): the nine test rows C-1..C-4.
#
# Geometry (missions/worlds/default.yaml and world/data/): the table frame has
# z up and its origin under the pivot; rig angle 0 puts the arm base at
# (R, 0, H) = (0.50, 0, 0.48). The target stands on its dock B with dock A
# (the one to dock with) facing up, 0.168 m tall. The camera sits 60 mm
# radially outside the end dock and 20 mm behind its face, its image x along
# the orbit (tangential): the rig's turning centres the marker in image x;
# what is radial (image y) and vertical is the arm's to reach.
#
# Search poses (arm_start_deg): the zig-zag q = [a, 0, -a, -a, 0, a] keeps the
# end dock pointing straight down over (0.50, 0) at height 0.386 - 0.252 cos a.
#   near: a = 63.36 deg -> end dock 0.273 m, camera 0.125 m over a flat target's top
#   far:  a = 81.33 deg -> end dock 0.348 m, camera 0.200 m over it
# Near and far (the paper's 25 mm and 100 mm between the docks): this camera
# needs a standoff of about 100 mm to hold the marker and the whole tag in its
# view (65 deg hfov, 60 mm beside the dock), so the start gap between the dock
# faces is that standoff plus the paper's distance: 105 mm (near) and 180 mm
# (far).
#
# Targets are turned 90 deg (yaw) so the marker and tag lie along the orbit
# (image x) and the radial spread in image y stays +-20 mm.
#   C-1: under the arm, between the end dock and the camera (r = 0.53 m).
#   C-2: displaced half a module width (42 mm) radially inwards (left) or
#        outwards (right); the rig cannot fix that, the arm has to reach.
#   C-3: on a 25 deg wedge (falls off if pushed), its dock tilted 25 deg; the
#        wedge is placed so the tilted dock's centre is at r = 0.53 m. The
#        slope rises along the wedge's yaw, the dock tilts the other way:
#        back = tilted towards the pivot, front = away from it, left/right =
#        tilted along the orbit (+y / -y).
#        Wedge centre = dock centre - 0.168 sin(25 deg) = 0.071 m along the tilt.
#   C-4: a placement drawn per seed from the eight rows above, carried round
#        the pivot 40..320 deg away from the rig's start: the complete circular
#        search (the default direction) before the docking.
#
# `noise: ideal` is the paper's noise-free simulation; run the hardware-like
# table with `dock6d batch ... --noise hardware_like`.
defaults:
  noise: ideal
  runs: 10
  rig_start_deg: 3.0
  time_limit_s: 240
  arm_start_deg: [81.33, 0, -81.33, -81.33, 0, 81.33]

scenarios:
  - name: C-1 near
    category: C-1
    setting: near
    target: {position_m: [0.53, 0.0, 0.0], rpy_deg: [0, 0, 90]}
    arm_start_deg: [63.36, 0, -63.36, -63.36, 0, 63.36]
    seed: 1001
  - name: C-1 far
    category: C-1
    setting: far
    target: {position_m: [0.53, 0.0, 0.0], rpy_deg: [0, 0, 90]}
    seed: 2001
  - name: C-2 left
    category: C-2
    setting: left
    target: {position_m: [0.488, 0.0, 0.0], rpy_deg: [0, 0, 90]}
    seed: 3001
  - name: C-2 right
    category: C-2
    setting: right
    target: {position_m: [0.572, 0.0, 0.0], rpy_deg: [0, 0, 90]}
    seed: 4001
  - name: C-3 back
    category: C-3
    setting: back
    target: {position_m: [0.601, 0.0, 0.0], rpy_deg: [0, 0, 0]}
    on_wedge: true
    wedge_angle_deg: 25
    seed: 5001
  - name: C-3 front
    category: C-3
    setting: front
    target: {position_m: [0.459, 0.0, 0.0], rpy_deg: [0, 0, 180]}
    on_wedge: true
    wedge_angle_deg: 25
    seed: 6001
  - name: C-3 left
    category: C-3
    setting: left
    target: {position_m: [0.53, -0.071, 0.0], rpy_deg: [0, 0, -90]}
    on_wedge: true
    wedge_angle_deg: 25
    seed: 7001
  - name: C-3 right
    category: C-3
    setting: right
    target: {position_m: [0.53, 0.071, 0.0], rpy_deg: [0, 0, 90]}
    on_wedge: true
    wedge_angle_deg: 25
    seed: 8001
  - name: C-4
    category: C-4
    setting: "*"
    random_from: [C-1 near, C-1 far, C-2 left, C-2 right, C-3 back, C-3 front, C-3 left, C-3 right]
    random_rig_offset_deg: [40, 320]
    time_limit_s: 480
    seed: 9001
