chain:
  base_mount: {}
  modules:
    - {module: superbot_module.yaml}
  camera_in_end_dock: {rpy_deg: [0, 0, 90]}
