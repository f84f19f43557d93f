# Recoverable: the middle of the image (where centring brings the marker)
# covered for 3 s from 2 s into the first centring.
faults:
  - {type: occlusion, during: center, start_s: 2, duration_s: 3, rect_px: [160, 120, 320, 240]}
