# Only the second dock attempt's latch commands do nothing (none if the
# first attempt docks).
faults:
  - {type: latch_failure, on_attempt: 2}
expect: docked
