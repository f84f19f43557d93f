# The hardware file of the rig that `dock6d emulate` plays with the default
# world (missions/worlds/default.yaml): its arm, the camera's nominal
# intrinsics (640x480, 65 deg horizontal field of view) and the rig's data
# sheet. The format: world/hardware/hardware_file.hpp.
hardware:
  chain: ../../world/data/arm_2modules.yaml
  camera: {width_px: 640, height_px: 480, fx: 502.2993846775969, fy: 502.2993846775969,
           cx: 319.5, cy: 239.5, distortion: [0, 0, 0, 0, 0]}
  camera_timeout_s: 5
  rig: {pivot_point_m: [-0.5, 0, -0.48], pivot_axis: [0, 0, 1],
        wheel_inertia_kg_m2: 0.00256, wheel_max_speed_rad_s: 30}
  bus: {module_timeout_s: 1.5, heartbeat_period_s: 0.1, reconnect_period_s: 0.1}
