# The wheel's driver clamps commands to 20 rad/s from t = 1 s. Measured on
# C-1 near, seed 1001 (eighth session): the search and centring manage
# within 20 rad/s and the run docks (88.1 s simulated, against 73.1 s
# without the fault), so a saturated wheel is a recoverable fault here. A
# wheel that does not follow its command at all is wheel_stuck.yaml.
faults:
  - {type: wheel_saturation, start_s: 1, max_rad_s: 20}
expect: docked
