# The second module dies for good at t = 30 s.
faults:
  - {type: module_dead, module: 1, start_s: 30}
