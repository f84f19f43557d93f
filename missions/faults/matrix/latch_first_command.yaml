# Recoverable: the first latch command does nothing (today's count).
faults:
  - {type: latch_failure, count: 1}
expect: docked
