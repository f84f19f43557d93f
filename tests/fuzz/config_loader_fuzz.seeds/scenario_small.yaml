scenarios:
  - name: C-3 back
    category: C-3
    target: {position_m: [0.62, 0.0, 0.0], rpy_deg: [0, 25, 0]}
    on_wedge: true
    wedge_angle_deg: 25
    noise: {profile: hardware_like, encoder_noise_deg: 0.2}
    runs: 2
    seed: 7
  - name: C-4
    category: C-4
    random_from: [C-3 back]
    random_rig_offset_deg: [40, 320]
