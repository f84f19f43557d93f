# Joint 3 stops moving for 4 s while the dock path is executed.
faults:
  - {type: joint_stall, during: execute, start_s: 0.5, duration_s: 4, joint: 3}
# The stall comes back with every attempt's execute: each one stalls.
expect: {outcome: stopped, reason: arm_stalled, within_s: 300}
