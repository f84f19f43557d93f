# Recoverable: a band down the middle of the image (where centring brings
# the marker) covered for 3 s from 20 s into the first centring.
faults:
  - {type: occlusion, during: center, start_s: 20, duration_s: 3, rect_px: [200, 0, 240, 480]}
expect: docked
