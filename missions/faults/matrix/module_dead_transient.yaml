# The second module stops answering for 3 s during execute.
faults:
  - {type: module_dead, module: 1, during: execute, start_s: 1, duration_s: 3}
