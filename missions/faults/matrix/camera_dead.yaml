# Safe stop: the camera never comes back after t = 20 s (search and center
# hold the wheel still and fail with camera_silent).
faults:
  - {type: camera_blackout, start_s: 20}
# Each of the 4 attempts gives up after 20 s without a frame.
expect: {outcome: stopped, reason: camera_silent, within_s: 150}
