# The emulated rig (missions/hardware/emulated.yaml) with the arm's six
# joints on Dynamixel X-series servos: `dock6d emulate --servo-port P`
# serves them as ids 1..6 in chain order, each straight on its joint.
hardware:
  chain: ../../world/data/arm_2modules.yaml
  camera: {width_px: 640, height_px: 480, fx: 502.2993846775969, fy: 502.2993846775969,
           cx: 319.5, cy: 239.5, distortion: [0, 0, 0, 0, 0]}
  camera_timeout_s: 5
  rig: {pivot_point_m: [-0.5, 0, -0.48], pivot_axis: [0, 0, 1],
        wheel_inertia_kg_m2: 0.00256, wheel_max_speed_rad_s: 30}
  bus: {module_timeout_s: 1.5, heartbeat_period_s: 0.1, reconnect_period_s: 0.1}
  servos:
    - {id: 1, direction: 1, zero_deg: 0, gear_ratio: 1}
    - {id: 2, direction: 1, zero_deg: 0, gear_ratio: 1}
    - {id: 3, direction: 1, zero_deg: 0, gear_ratio: 1}
    - {id: 4, direction: 1, zero_deg: 0, gear_ratio: 1}
    - {id: 5, direction: 1, zero_deg: 0, gear_ratio: 1}
    - {id: 6, direction: 1, zero_deg: 0, gear_ratio: 1}
