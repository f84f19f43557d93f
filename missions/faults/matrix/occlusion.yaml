# Recoverable: the left half of the image covered for 3 s while the arm moves
# out to the dock.
faults:
  - {type: occlusion, during: execute, duration_s: 3, rect_px: [0, 0, 320, 480], grey: 0}
