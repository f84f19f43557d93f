# The second module dies for good at t = 30 s.
faults:
  - {type: module_dead, module: 1, start_s: 30}
# Named after the bus's 1.5 s module timeout; the wheel then ramps to rest.
expect: {outcome: stopped, reason: module_dead, within_s: 60}
