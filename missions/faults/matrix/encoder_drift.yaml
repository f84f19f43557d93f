# Joint 1's encoder drifts by 0.002 rad/s from t = 30 s.
faults:
  - {type: encoder_drift, joint: 1, start_s: 30, drift_rad_s: 0.002}
# Nothing reads the drift; measured on C-1 near, seed 1001 (eighth
# session), the run docks and lifts with it (77.3 s simulated, about
# 0.09 rad of drift by the end). A larger drift would end lift_failed or
# dock_miss.
expect: docked
