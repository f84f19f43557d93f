# Chain calibration as a mission (issue 14): the arm moves through a pose set
# chosen for good conditioning while its camera looks at the tag board lying
# on the table, records a dataset folder (calibration/README.md's format) in
# the run's --out folder, solves the joint zero offsets, the connection, the
# camera mount, the board's pose and the intrinsics, and writes
# calibration.yaml beside it (OUT/calibration.yaml, OUT/dataset/).
#
# Run: dock6d run missions/calibrate.yaml --world missions/worlds/calibration_board.yaml --scenario missions/scenarios/calibration.yaml#calibration --build-seed 3 --out out/calibrate
mission: calibrate
description: Record views of the tag board over a well-spread pose set, solve the chain calibration
tick_period_s: 0.05
max_time_s: 900
tree:
  sequence:
    - record_calibration_views: {views: 20, seed: 1, out: views}
    - solve_calibration: {views: "{views}"}
