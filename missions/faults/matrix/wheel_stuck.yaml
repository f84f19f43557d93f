# Safe stop: the wheel ignores commands for good from t = 1 s (search and
# center fail with wheel_fault).
faults:
  - {type: wheel_stuck, start_s: 1}
expect: {outcome: stopped, reason: wheel_fault, within_s: 60}
