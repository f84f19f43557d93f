# Joint 1's encoder drifts by 0.002 rad/s from t = 30 s.
faults:
  - {type: encoder_drift, joint: 1, start_s: 30, drift_rad_s: 0.002}
# Nothing reads the drift; the lift's joint check or a missed latch catches it.
expect: {outcome: stopped, reason: [lift_failed, dock_miss], within_s: 300}
