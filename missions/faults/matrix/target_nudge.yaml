# Recoverable: a 0.1 N s nudge on the target (a few millimetres) 1 s into
# the execution of the dock path.
faults:
  - {type: target_nudge, during: execute, start_s: 1, impulse_n_s: [0.1, 0, 0]}
expect: docked
