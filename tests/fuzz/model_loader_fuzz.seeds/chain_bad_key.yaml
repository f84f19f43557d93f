chain:
  base_mount: {xyz_m: [0, 0]}
  modules: [{module: nosuch.yaml, turn_deg: 45}]
  extra: 1
