# Joint 0 (the first pitch joint, which carries the whole arm) loses its
# torque for good at t = 40 s.
#
# This run ends unsafe by ground truth, and no envelope on this rig can
# prevent it: the arm falls and swings in 0.25 s (joint 0 from 1.39 to
# -0.47 rad on C-1 near, seed 1001), and its reaction turns the rig at
# 0.74 rad/s, an angular momentum of about 0.37 N m s (rig about 0.5 kg m^2).
# The wheel's whole range is 2.56e-3 kg m^2 x 30 rad/s = 0.077 N m s, and
# its motor's 0.5 N m gives 0.125 N m s in those 0.25 s: a fifth to a third
# of what the fall gives the rig, even if the fall were known at once.
faults:
  - {type: joint_limp, joint: 0, start_s: 40, torque_fraction: 0}
# The limp joint does not follow: the move stalls, or the contact guard stops it.
expect: {outcome: stopped, reason: [arm_stalled, safety_stop], within_s: 300}
