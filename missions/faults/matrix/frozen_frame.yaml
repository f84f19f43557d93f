# Recoverable: the driver repeats one picture for 2 s, from 1 s into the
# first centring.
faults:
  - {type: frozen_frame, during: center, start_s: 1, duration_s: 2}
expect: docked
