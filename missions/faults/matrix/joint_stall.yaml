# Joint 3 stops moving for 4 s while the dock path is executed.
faults:
  - {type: joint_stall, during: execute, start_s: 0.5, duration_s: 4, joint: 3}
