# Recoverable: a 0.02 N s nudge on the target when the dock approach starts.
faults:
  - {type: target_nudge, during: dock, impulse_n_s: [0.02, 0, 0]}
