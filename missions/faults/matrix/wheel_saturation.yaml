# The wheel's driver clamps commands to 20 rad/s from t = 1 s (the search
# jumps to 28: wheel_fault).
faults:
  - {type: wheel_saturation, start_s: 1, max_rad_s: 20}
expect: {outcome: stopped, reason: wheel_fault, within_s: 90}
