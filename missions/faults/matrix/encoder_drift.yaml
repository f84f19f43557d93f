# Joint 1's encoder drifts by 0.002 rad/s from t = 30 s.
faults:
  - {type: encoder_drift, joint: 1, start_s: 30, drift_rad_s: 0.002}
