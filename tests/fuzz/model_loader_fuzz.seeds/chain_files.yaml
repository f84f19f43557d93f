# System B of the paper: two SuperBot modules (6 DOF) hanging from the bar end.
# Arm-base frame: fixed to the bar end, x along the bar (outwards from the
# pivot), z up (parallel to the pivot axis). Module m1's dock A is bolted
# under a 10 mm bracket with its face up, so with all joints at zero the arm
# hangs straight down and the end dock (m2's dock B) faces the table.
chain:
  name: arm_2modules
  base_mount: {xyz_m: [0, 0, -0.010]}
  modules:
    - {module: superbot_module.yaml, name: m1}
    - {module: superbot_module.yaml, name: m2, turn_deg: 0}   # dock B of m1 mated to dock A of m2
  # Camera frame (OpenCV: x right, y down, z along the optical axis) in the
  # end dock's frame: 60 mm beside the dock centre along the dock's x, 20 mm
  # behind its face, looking along the dock normal; image x along the dock's y
  # (perpendicular to the bar when the arm hangs straight).
  camera_in_end_dock: {xyz_m: [0.060, 0, -0.020], rpy_deg: [0, 0, 90]}
