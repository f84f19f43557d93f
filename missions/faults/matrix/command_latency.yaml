# Recoverable: commands arrive 40 ms late, plus up to 20 ms of jitter.
faults:
  - {type: command_latency, delay_s: 0.04, jitter_s: 0.02, seed: 3}
expect: docked
