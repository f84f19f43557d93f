# Recoverable: the wheel ignores commands for 3 s during the search.
faults:
  - {type: wheel_stuck, start_s: 2, duration_s: 3}
expect: docked
