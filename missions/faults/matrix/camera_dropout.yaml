# Recoverable: the camera sends nothing for 2.5 s while the rig is centred.
faults:
  - {type: camera_blackout, start_s: 20, duration_s: 2.5}
expect: docked
