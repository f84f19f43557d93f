# Joint 0 (the first pitch joint, which carries the whole arm) loses its
# torque for good at t = 40 s.
faults:
  - {type: joint_limp, joint: 0, start_s: 40, torque_fraction: 0}
