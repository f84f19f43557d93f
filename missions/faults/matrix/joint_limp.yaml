# Joint 1 loses its torque for good at t = 40 s (the arm sags).
faults:
  - {type: joint_limp, joint: 1, start_s: 40, torque_fraction: 0}
