# The second module stops answering for 3 s during execute.
faults:
  - {type: module_dead, module: 1, during: execute, start_s: 1, duration_s: 3}
# 3 s is past the bus's 1.5 s module timeout: stopped as on hardware.
expect: {outcome: stopped, reason: module_dead, within_s: 150}
