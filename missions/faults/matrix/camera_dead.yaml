# Safe stop: the camera never comes back after t = 20 s (search and center
# hold the wheel still and fail with camera_silent).
faults:
  - {type: camera_blackout, start_s: 20}
