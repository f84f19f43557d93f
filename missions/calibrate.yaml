# Chain calibration as a mission (issue 14): the arm moves through a pose set
# chosen for good conditioning while its camera looks at the tag board lying
# on the table, records a dataset folder (calibration/README.md's format) in
# the run's --out folder, solves the joint zero offsets, the connection, the
# camera mount, the board's pose and the intrinsics, and writes
# calibration.yaml beside it (OUT/calibration.yaml, OUT/dataset/).
#
# Run: dock6d run missions/calibrate.yaml --world missions/worlds/calibration_board.yaml --scenario missions/scenarios/calibration.yaml#calibration --build-seed 3 --out out/calibrate
#
# Why these settings (docs/results.md, Calibration as a mission over 10
# build seeds, tenth session): the encoders read 0.15 deg of noise, and a
# view's joint angles are the mean of its readings, which the solve takes as
# exact; at 20 Hz over 1.5 s (30 readings, 0.027 deg a joint) that error was
# the largest left. The mission ticks (and reads the encoders) at 100 Hz and
# averages 10 s a pose (1000 readings), over 30 poses; 8000 candidates
# leave enough poses whose joint loads keep their sign (load_sign_margin_rad)
# for the rotation spread min_spread_deg asks (3000 did not on build seed 8).
mission: calibrate
description: Record views of the tag board over a well-spread pose set, solve the chain calibration
tick_period_s: 0.01
max_time_s: 900
tree:
  sequence:
    - record_calibration_views: {views: 30, seed: 1, average_s: 10, candidates: 8000, out: views}
    - solve_calibration: {views: "{views}"}
