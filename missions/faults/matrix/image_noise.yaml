# Recoverable: bursts of pixel noise (sigma 25 grey levels), 0.5 s every 10 s.
faults:
  - {type: image_noise, start_s: 10, duration_s: 0.5, repeat_every_s: 10, sigma: 25, seed: 7}
expect: docked
