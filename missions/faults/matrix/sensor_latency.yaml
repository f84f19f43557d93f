# Recoverable: readings and frames arrive 60 ms late, plus up to 30 ms of
# jitter, for 30 s from t = 10 s.
faults:
  - {type: sensor_latency, start_s: 10, duration_s: 30, delay_s: 0.06, jitter_s: 0.03, seed: 5}
expect: docked
