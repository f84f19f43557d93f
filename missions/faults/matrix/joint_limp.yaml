# Joint 0 (the first pitch joint, which carries the whole arm) loses its
# torque for good at t = 40 s.
faults:
  - {type: joint_limp, joint: 0, start_s: 40, torque_fraction: 0}
# The limp joint does not follow: the move stalls, or the contact guard stops it.
expect: {outcome: stopped, reason: [arm_stalled, safety_stop], within_s: 300}
