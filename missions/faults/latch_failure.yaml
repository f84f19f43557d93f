# The first latch command does nothing (a stuck SINGO motor): dock fails with
# dock_miss and the mission's retry docks again.
faults:
  - {type: latch_failure, count: 1}
