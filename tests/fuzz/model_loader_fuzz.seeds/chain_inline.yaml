chain:
  name: inline
  base_mount: {xyz_m: [0, 0, -0.010]}
  modules:
    - module:
      name: superbot
      joints:
        - name: pitch_a
          kind: pitch
          origin: {xyz_m: [0, 0, -0.021], rpy_deg: [180, 0, 0]}
          axis: [1, 0, 0]
          limits_deg: [-90, 90]
          max_speed_rad_s: 1.5
          max_torque_nm: 2.5
        - name: roll
          kind: roll
          origin: {xyz_m: [0, 0, 0.063]}
          axis: [0, 0, 1]
          limits_deg: [-180, 180]
          max_speed_rad_s: 2.0
          max_torque_nm: 1.5
        - name: pitch_b
          kind: pitch
          origin: {xyz_m: [0, 0, 0.063]}
          axis: [1, 0, 0]
          limits_deg: [-90, 90]
          max_speed_rad_s: 1.5
          max_torque_nm: 2.5
      links:
        - name: plate_a
          box_size_m: [0.084, 0.084, 0.021]
          box_center: {xyz_m: [0, 0, -0.0105]}
          mass_kg: 0.06
          com_m: [0, 0, -0.0105]
          inertia_kgm2: [3.7485e-5, 3.7485e-5, 7.056e-5]
        - name: half_a
          box_size_m: [0.084, 0.084, 0.063]
          box_center: {xyz_m: [0, 0, 0.0315]}
          mass_kg: 0.19
          com_m: [0, 0, 0.0315]
          inertia_kgm2: [1.74562e-4, 1.74562e-4, 2.2344e-4]
        - name: half_b
          box_size_m: [0.084, 0.084, 0.063]
          box_center: {xyz_m: [0, 0, 0.0315]}
          mass_kg: 0.19
          com_m: [0, 0, 0.0315]
          inertia_kgm2: [1.74562e-4, 1.74562e-4, 2.2344e-4]
        - name: plate_b
          box_size_m: [0.084, 0.084, 0.021]
          box_center: {xyz_m: [0, 0, 0.0105]}
          mass_kg: 0.06
          com_m: [0, 0, 0.0105]
          inertia_kgm2: [3.7485e-5, 3.7485e-5, 7.056e-5]
      dock_b: {xyz_m: [0, 0, 0.021]}
    - {module: superbot_module.yaml, connection: {xyz_m: [0, 0, 0.001], rpy_deg: [0, 0, 90]}}
  camera_in_end_dock: {xyz_m: [0.060, 0, -0.020], rpy_deg: [0, 0, 90]}
