# The reaction wheel ignores commands for 4 s during the search.
faults:
  - {type: wheel_stuck, start_s: 2, duration_s: 4}
