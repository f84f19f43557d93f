# Recoverable: a 1.5 N push on the target for 0.2 s at t = 12 s.
faults:
  - {type: target_push, start_s: 12, duration_s: 0.2, force_n: [0, 1.5, 0]}
expect: docked
