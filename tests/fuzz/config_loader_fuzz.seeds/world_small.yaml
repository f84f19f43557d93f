seed: 3
arm:
  chain_file: ../../world/data/arm_2modules.yaml
  initial_joints_deg: [0, 0, 0, 0, 0, 0]
target_module:
  module_file: ../../world/data/superbot_module.yaml
  tag_id: 5
pivot:
  valleys: [{center_deg: 10, width_deg: 5, extra_friction_nm: 0.01}]
camera: {width_px: 320, height_px: 240, distortion: [0.1, 0, 0, 0, 0]}
noise_profiles:
  rough: {base: hardware_like, pixel_noise_sigma: 3}
noise: rough
