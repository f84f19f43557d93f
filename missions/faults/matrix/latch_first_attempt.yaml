# Recoverable: every latch command of the first dock attempt does nothing.
faults:
  - {type: latch_failure, attempts: 1}
expect: docked
