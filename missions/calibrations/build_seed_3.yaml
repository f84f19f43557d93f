# The calibration of the robot of build seed 3 (hardware_built), made by
# missions/calibrate.yaml (docs/results.md, ninth session): an example for
# the `calibration:` key of a mission (missions/README.md).
# dock6d calibration (format: calibration/README.md). Poses are row-major 4x4.
kind: chain
rms_px: 0.216101
ee_T_camera: [0.011007779456531683, -0.99904498126823393, 0.042284207385153143, 0.058197180733604185, 0.99991960753243192, 0.010731570373346884, -0.0067536560105876178, 0.0011576547999493769, 0.0062934301953546448, 0.042355150809272102, 0.99908279633687036, -0.01684204138029434, 0, 0, 0, 1]
base_T_board: [0.9999578679303206, 0.0091391887732986885, -0.00085883223830115346, -0.00044698786508076422, 0.0091512950687037669, -0.99984036358017503, 0.015346046866516735, 0.01161145550118237, -0.00071844471816039784, -0.015353259733028059, -0.99988187364946124, -0.47997251640819188, 0, 0, 0, 1]
intrinsics:
  width: 640
  height: 480
  fx: 506.57676169013234
  fy: 487.67819352434913
  cx: 317.39195751699407
  cy: 237.32066538500729
  distortion: [-0.051385100739504912, 0.003538046395914323, 0, 0, 0]
chain:
  name: "arm_2modules"
  dof: 6
  modules: 2
joint_names: ["m1.pitch_a", "m1.roll", "m1.pitch_b", "m2.pitch_a", "m2.roll", "m2.pitch_b"]
joint_offsets_rad: [0, -0.0028234932803577334, 0, 0, 0.031948567151266129, 0]
connections:
  - {module: 1, matrix: [0.99999918373995211, 0.0012259475203730585, -0.00035996125739896608, -0.00021233578737373863, 0.0012274088661361974, -0.99999089093963167, 0.0040879707969659548, 0.00072563972442666344, -0.00035494634082822981, -0.0040884092797575152, -0.99999157942587513, 0.00041293061665141693, 0, 0, 0, 1]}
summary:
  status: CONVERGENCE
  usable: true
  message: "Function tolerance reached. |cost_change|/cost: 9.327072e-12 <= 1.000000e-10"
  iterations: 4
  initial_rms_px: 7.74303
  rms_px: 0.216101
  views: 20
  corners: 1228
  held:
    - "p1: held by the options (estimate_tangential false)"
    - "p2: held by the options (estimate_tangential false)"
    - "k3: held by the options (estimate_k3 false)"
    - "joint_offset[0] (m1.pitch_a): the data cannot tell it apart from the parameters before it (intrinsics, board, camera mount, connections, joint offsets, base angles, gear play in this order)"
    - "joint_offset[2] (m1.pitch_b): the data cannot tell it apart from the parameters before it (intrinsics, board, camera mount, connections, joint offsets, base angles, gear play in this order)"
    - "joint_offset[3] (m2.pitch_a): the data cannot tell it apart from the parameters before it (intrinsics, board, camera mount, connections, joint offsets, base angles, gear play in this order)"
    - "joint_offset[5] (m2.pitch_b): the data cannot tell it apart from the parameters before it (intrinsics, board, camera mount, connections, joint offsets, base angles, gear play in this order)"
    - "base_angle[19]: the data cannot tell it apart from the parameters before it (intrinsics, board, camera mount, connections, joint offsets, base angles, gear play in this order)"
    - "gear_play[0] (m1.pitch_a): the data cannot tell it apart from the parameters before it (intrinsics, board, camera mount, connections, joint offsets, base angles, gear play in this order)"
    - "gear_play[2] (m1.pitch_b): the data cannot tell it apart from the parameters before it (intrinsics, board, camera mount, connections, joint offsets, base angles, gear play in this order)"
    - "gear_play[3] (m2.pitch_a): the data cannot tell it apart from the parameters before it (intrinsics, board, camera mount, connections, joint offsets, base angles, gear play in this order)"
  skipped_images: []
parameters:
  - {name: "fx", value: 506.5767617, sigma: 0.3673, unit: "px", held: false}
  - {name: "fy", value: 487.6781935, sigma: 0.3476, unit: "px", held: false}
  - {name: "cx", value: 317.3919575, sigma: 0.2227, unit: "px", held: false}
  - {name: "cy", value: 237.3206654, sigma: 0.2265, unit: "px", held: false}
  - {name: "k1", value: -0.05138510074, sigma: 0.001451, unit: "", held: false}
  - {name: "k2", value: 0.003538046396, sigma: 0.002765, unit: "", held: false}
  - {name: "p1", value: 0, sigma: 0, unit: "", held: true}
  - {name: "p2", value: 0, sigma: 0, unit: "", held: true}
  - {name: "k3", value: 0, sigma: 0, unit: "", held: true}
  - {name: "base_T_board.rx", value: 0.07542609422, sigma: 0.0004102, unit: "rad", held: false}
  - {name: "base_T_board.ry", value: -0.04343020962, sigma: 0.0003636, unit: "rad", held: false}
  - {name: "base_T_board.rz", value: -0.006553843244, sigma: 0.0002098, unit: "rad", held: false}
  - {name: "base_T_board.tx", value: -0.006470204295, sigma: 0.0001427, unit: "m", held: false}
  - {name: "base_T_board.ty", value: -0.003293364277, sigma: 9.586e-05, unit: "m", held: false}
  - {name: "base_T_board.tz", value: -0.01051769526, sigma: 0.0001543, unit: "m", held: false}
  - {name: "camera_in_end_dock.rx", value: 0.006797529059, sigma: 0.0005339, unit: "rad", held: false}
  - {name: "camera_in_end_dock.ry", value: -0.06280660149, sigma: 0.0003363, unit: "rad", held: false}
  - {name: "camera_in_end_dock.rz", value: -0.009431768017, sigma: 0.0001394, unit: "rad", held: false}
  - {name: "camera_in_end_dock.tx", value: 0.01681283787, sigma: 0.0001508, unit: "m", held: false}
  - {name: "camera_in_end_dock.ty", value: -0.003514002188, sigma: 0.0001709, unit: "m", held: false}
  - {name: "camera_in_end_dock.tz", value: -0.005188542749, sigma: 0.0002522, unit: "m", held: false}
  - {name: "connection[1].rx", value: 0.004088202539, sigma: 0.0002813, unit: "rad", held: false}
  - {name: "connection[1].ry", value: -0.0003574548921, sigma: 0.0004451, unit: "rad", held: false}
  - {name: "connection[1].rz", value: -0.001226681944, sigma: 8.998e-05, unit: "rad", held: false}
  - {name: "connection[1].tx", value: -0.0002123357874, sigma: 7.794e-05, unit: "m", held: false}
  - {name: "connection[1].ty", value: -0.0007256397244, sigma: 9.347e-05, unit: "m", held: false}
  - {name: "connection[1].tz", value: -0.0004129306167, sigma: 9.893e-05, unit: "m", held: false}
  - {name: "joint_offset[0] (m1.pitch_a)", value: 0, sigma: 0, unit: "rad", held: true}
  - {name: "joint_offset[1] (m1.roll)", value: -0.00282349328, sigma: 0.000272, unit: "rad", held: false}
  - {name: "joint_offset[2] (m1.pitch_b)", value: 0, sigma: 0, unit: "rad", held: true}
  - {name: "joint_offset[3] (m2.pitch_a)", value: 0, sigma: 0, unit: "rad", held: true}
  - {name: "joint_offset[4] (m2.roll)", value: 0.03194856715, sigma: 0.0004428, unit: "rad", held: false}
  - {name: "joint_offset[5] (m2.pitch_b)", value: 0, sigma: 0, unit: "rad", held: true}
  - {name: "base_angle[0]", value: 0.008050836909, sigma: 0.0001518, unit: "rad", held: false}
  - {name: "base_angle[1]", value: 0.009505678456, sigma: 0.0002047, unit: "rad", held: false}
  - {name: "base_angle[2]", value: 0.006711235464, sigma: 0.0001843, unit: "rad", held: false}
  - {name: "base_angle[3]", value: 0.006349502449, sigma: 0.000225, unit: "rad", held: false}
  - {name: "base_angle[4]", value: 0.007147445048, sigma: 0.000241, unit: "rad", held: false}
  - {name: "base_angle[5]", value: 0.004477492785, sigma: 0.000142, unit: "rad", held: false}
  - {name: "base_angle[6]", value: 0.001955468257, sigma: 0.0001139, unit: "rad", held: false}
  - {name: "base_angle[7]", value: 0.0008061148136, sigma: 0.0001016, unit: "rad", held: false}
  - {name: "base_angle[8]", value: 0.001595447785, sigma: 0.0001382, unit: "rad", held: false}
  - {name: "base_angle[9]", value: 0.001795791201, sigma: 0.0001566, unit: "rad", held: false}
  - {name: "base_angle[10]", value: 0.0005738743943, sigma: 0.0002132, unit: "rad", held: false}
  - {name: "base_angle[11]", value: 0.001730898791, sigma: 0.0002584, unit: "rad", held: false}
  - {name: "base_angle[12]", value: 0.002687783309, sigma: 0.0002283, unit: "rad", held: false}
  - {name: "base_angle[13]", value: 0.0006615311762, sigma: 0.0001786, unit: "rad", held: false}
  - {name: "base_angle[14]", value: -0.0003328211889, sigma: 0.0002155, unit: "rad", held: false}
  - {name: "base_angle[15]", value: -0.0003659716089, sigma: 0.000247, unit: "rad", held: false}
  - {name: "base_angle[16]", value: 0.001272826116, sigma: 0.0002506, unit: "rad", held: false}
  - {name: "base_angle[17]", value: -3.744822217e-05, sigma: 0.0001713, unit: "rad", held: false}
  - {name: "base_angle[18]", value: 0.0006146586715, sigma: 0.0001357, unit: "rad", held: false}
  - {name: "base_angle[19]", value: 0, sigma: 0, unit: "rad", held: true}
  - {name: "gear_play[0] (m1.pitch_a)", value: 0, sigma: 0, unit: "rad", held: true}
  - {name: "gear_play[1] (m1.roll)", value: 0.004390342777, sigma: 3.982e-05, unit: "rad", held: false}
  - {name: "gear_play[2] (m1.pitch_b)", value: 0, sigma: 0, unit: "rad", held: true}
  - {name: "gear_play[3] (m2.pitch_a)", value: 0, sigma: 0, unit: "rad", held: true}
  - {name: "gear_play[4] (m2.roll)", value: 0.004141117204, sigma: 4.502e-05, unit: "rad", held: false}
  - {name: "gear_play[5] (m2.pitch_b)", value: 0.004369155542, sigma: 9.515e-05, unit: "rad", held: false}
