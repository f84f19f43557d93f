# A SuperBot-like module: 168 x 84 x 84 mm, 0.5 kg, three joints.
# Frames (world/data/README.md): dock A frame at the centre of dock A's face,
# z out of the face, so the body lies along -z. Each joint frame has z along
# the module's long axis pointing towards dock B; pitch joints turn about
# their x, the roll joint about the long axis (z).
#
#   dock A |plate_a| pitch_a |  half_a  | roll |  half_b  | pitch_b |plate_b| dock B
#          0      21 mm                  84 mm             147 mm         168 mm
module:
  name: superbot
  joints:
    - name: pitch_a
      kind: pitch
      origin: {xyz_m: [0, 0, -0.021], rpy_deg: [180, 0, 0]}   # in dock A's frame
      axis: [1, 0, 0]
      limits_deg: [-90, 90]
      max_speed_rad_s: 1.5
      max_torque_nm: 2.5
    - name: roll
      kind: roll
      origin: {xyz_m: [0, 0, 0.063]}                          # in pitch_a's frame
      axis: [0, 0, 1]
      limits_deg: [-180, 180]
      max_speed_rad_s: 2.0
      max_torque_nm: 1.5
    - name: pitch_b
      kind: pitch
      origin: {xyz_m: [0, 0, 0.063]}                          # in roll's frame
      axis: [1, 0, 0]
      limits_deg: [-90, 90]
      max_speed_rad_s: 1.5
      max_torque_nm: 2.5
  links:
    # links[0] is fixed to dock A (frame: dock A); links[i] moves with joints[i-1].
    # Inertias are solid boxes about the centre of mass: m/12 (b^2 + c^2).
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
  dock_b: {xyz_m: [0, 0, 0.021]}                              # in pitch_b's frame
