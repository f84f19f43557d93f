// {name, mission text, exact diagnostics} of the broken-file table (loader_errors_test.cpp).
{"malformed_yaml",
 "mission: t\ntree: [a, b\n",
 {"bad.yaml:3:1: malformed YAML: end of sequence flow not found (expected valid YAML)"}},
    {"empty_file",
     "",
     {"bad.yaml:1:1: a mission file is a mapping, got nothing (expected keys mission: and tree:)"}},
    {"not_a_mapping",
     "- a\n- b\n",
     {"bad.yaml:1:1: a mission file is a mapping, got a list (expected keys mission: and tree:)"}},
    {"unknown_top_key",
     "mission: t\ntre:\n  wait: {duration_s: 1}\n",
     {"bad.yaml:2:1: unknown key 'tre' in a mission file (expected one of: mission, description, "
      "blackboard, tree, tick_period_s, max_time_s, safety, calibration; did you mean 'tree'?)",
      "bad.yaml:1:1: missing key 'tree' (expected tree: with the root node)"}},
    {"calibration_not_a_file_name",
     "mission: t\ncalibration: [a]\ntree:\n  wait: {duration_s: 1}\n",
     {"bad.yaml:2:14: calibration: must be a file name, got a list (expected the calibration.yaml "
      "of `dock6d calibrate chain`, relative to this file)"}},
    {"calibration_file_missing",
     "mission: t\ncalibration: no_such_calibration.yaml\ntree:\n  wait: {duration_s: 1}\n",
     {"bad.yaml:2:14: cannot read calibration file 'no_such_calibration.yaml' (expected a "
      "calibration.yaml, relative to bad.yaml)"}},
    {"unknown_type_did_you_mean",
     "mission: t\ntree:\n  sequense:\n    - wait: {duration_s: 1}\n",
     {"bad.yaml:3:3: unknown node type 'sequense' (expected a registered node type; did you mean "
      "'sequence'?)"}},
    {"unknown_type",
     "mission: t\ntree: {frobnicate_all: {}}\n",
     {"bad.yaml:2:8: unknown node type 'frobnicate_all' (expected a registered node type, see "
      "dock6d nodes)"}},
    {"unknown_param",
     "mission: t\ntree: {wait: {duration: 1}}\n",
     {"bad.yaml:2:15: unknown parameter 'duration' for 'wait' (expected one of: name, duration_s; "
      "did you mean 'duration_s'?)",
      "bad.yaml:2:8: missing parameter 'duration_s' for 'wait' (expected duration_s: double, "
      "seconds of the tree's clock)"}},
    {"wrong_type",
     "mission: t\ntree: {wait: {duration_s: soon}}\n",
     {"bad.yaml:2:27: parameter 'duration_s' of 'wait' has the wrong type, got 'soon' (expected "
      "double)"}},
    {"quoted_number_is_a_string",
     "mission: t\ntree: {retry: {attempts: \"3\", child: {wait: {duration_s: 1}}}}\n",
     {"bad.yaml:2:26: parameter 'attempts' of 'retry' has the wrong type, got '3' (expected int)"}},
    {"bad_value",
     "mission: t\ntree: {wait: {duration_s: -1}}\n",
     {"bad.yaml:2:27: parameter 'duration_s' of 'wait' has a bad value '-1' (expected >= 0)"}},
    {"not_one_of",
     "mission: t\ntree: {log: {message: hi, level: loud}}\n",
     {"bad.yaml:2:34: parameter 'level' of 'log' has a bad value 'loud' (expected one of: info, "
      "warn, error)"}},
    {"missing_param",
     "mission: t\ntree:\n  sequence:\n    - fail: {}\n",
     {"bad.yaml:4:7: missing parameter 'code' for 'fail' (expected code: string, failure code)"}},
    {"not_snake_case",
     "mission: t\ntree: {fail: {code: Target-Lost}}\n",
     {"bad.yaml:2:21: parameter 'code' of 'fail' has a bad value 'Target-Lost' (expected a "
      "snake_case code like target_lost)"}},
    {"duplicate_param",
     "mission: t\ntree: {wait: {duration_s: 1, duration_s: 2}}\n",
     {"bad.yaml:2:30: duplicate parameter 'duration_s' for 'wait' (expected each parameter once)"}},
    {"unresolvable_reference",
     "mission: t\nblackboard: {dt_s: 1}\ntree: {wait: {duration_s: \"{dt}\"}}\n",
     {"bad.yaml:3:27: unresolvable reference '{dt}' for 'duration_s' of 'wait' (expected a name "
      "under blackboard:, a subtree remap, or an output of a node in this file; did you mean "
      "'dt_s'?)"}},
    {"reference_type_mismatch",
     "mission: t\nblackboard: {mode: fast}\ntree: {wait: {duration_s: \"{mode}\"}}\n",
     {"bad.yaml:3:27: reference '{mode}' is a string entry, but 'duration_s' of 'wait' is double "
      "(expected a double entry)"}},
    {"unquoted_reference",
     "mission: t\nblackboard: {dt: 1}\ntree: {wait: {duration_s: {dt}}}\n",
     {"bad.yaml:3:27: parameter 'duration_s' of 'wait' looks like an unquoted reference (expected "
      "\"{dt}\" in quotes)"}},
    {"output_type_conflict",
     "mission: t\nblackboard: {name: dock}\ntree: {increment: {key: name}}\n",
     {"bad.yaml:3:25: output 'key' of 'increment' writes int to 'name', which holds string "
      "(expected an int entry)"}},
    {"no_children",
     "mission: t\ntree: {sequence: []}\n",
     {"bad.yaml:2:8: 'sequence' needs at least 1 child, got 0 (expected a list of nodes)"}},
    {"decorator_without_child",
     "mission: t\ntree: {retry: {attempts: 2}}\n",
     {"bad.yaml:2:8: 'retry' needs a child (expected child: NODE)"}},
    {"two_keys_in_a_node",
     "mission: t\ntree:\n  sequence:\n    - wait: {duration_s: 1}\n      log: {message: x}\n",
     {"bad.yaml:4:7: a node has one key, its type, but this mapping has 2: 'wait', 'log' (expected "
      "one node per list item)"}},
    {"threshold_above_children",
     "mission: t\ntree: {parallel: {success_threshold: 3, children: [wait: {duration_s: 1}, wait: "
     "{duration_s: 2}]}}\n",
     {"bad.yaml:2:8: parameter 'success_threshold' of 'parallel' has a bad value '3' (expected 1 "
      "to 2, the number of children, or -1 to -2: -1 for all, -k for all but k-1)"}},
    {"reactive_with_two_running_children",
     "mission: t\ntree:\n  reactive_fallback:\n    - check: {key: \"{failure_code}\", op: exists}\n"
     "    - wait: {duration_s: 1}\n    - repeat: {times: 2, child: {log: {message: x}}}\n",
     {"bad.yaml:3:3: 'reactive_fallback' has 2 children that can return RUNNING (wait[1], "
      "repeat[2]): the first would restart every tick after it succeeded and halt the next, so "
      "the node would never end (expected at most one such child, with conditions and "
      "synchronous actions around it; put asynchronous steps in a sequence as one child)"}},
    {"switch_without_default",
     "mission: t\nblackboard: {mode: fast}\ntree:\n  switch: {variable: \"{mode}\", cases: [fast], "
     "children: [wait: {duration_s: 1}]}\n",
     {"bad.yaml:4:3: 'switch' needs at least 2 children, got 1 (expected a list of nodes)"}},
    {"conditions_of_the_wrong_type",
     "mission: t\nblackboard: {looks: 0}\ntree:\n  wait: {duration_s: 1, success_if: \"{looks}\", "
     "on_failure: {looks: [1, 2]}, on_success: x}\n",
     {"bad.yaml:4:68: 'on_failure' of 'wait' writes int[] to 'looks', which holds int (expected "
      "an int value)",
      "bad.yaml:4:89: 'on_success' of 'wait' must be a mapping, got 'x' (expected name: value "
      "pairs to write)",
      "bad.yaml:4:37: reference '{looks}' is an int entry, but 'success_if' of 'wait' is bool "
      "(expected a bool entry)"}},
    {"state_machine_targets",
     "mission: t\ntree:\n  state_machine:\n    initial: serch\n    states:\n      search: {tree: "
     "{wait: {duration_s: 1}}, on: {success: dok}}\n      dock: {tree: {wait: {duration_s: 1}}}\n",
     {"bad.yaml:6:61: transition to unknown state 'dok' (expected one of: search, dock, SUCCESS, "
      "FAILURE; did you mean 'dock'?)",
      "bad.yaml:3:3: initial state 'serch' is not a state (expected one of: search, dock; did you "
      "mean 'search'?)"}},
    {"recover_bad_code",
     "mission: t\ntree: {recover: {child: {wait: {duration_s: 1}}, on: {Lost: {wait: {duration_s: "
     "1}}}}}\n",
     {"bad.yaml:2:55: recovery key 'Lost' is not a failure code (expected a snake_case code like "
      "target_lost, or failure for any)"}},
    {"missing_subtree_file",
     "mission: t\ntree: {subtree: {file: nowhere.yaml}}\n",
     {"bad.yaml:2:8: cannot read subtree file 'nowhere.yaml' (expected a mission file, relative to "
      "bad.yaml)"}},
    {"blackboard_value",
     "mission: t\nblackboard: {a: {b: 1}}\ntree: {wait: {duration_s: 1}}\n",
     {"bad.yaml:2:17: blackboard entry 'a' has an unsupported value a mapping (expected a scalar "
      "or a list of scalars of one type)"}},
    {"every_problem_reported",
     "mission: t\ntree:\n  sequence:\n    - wait: {duration_s: x}\n    - fial: {code: a}\n    - "
     "check: {key: plain, op: eq, value: 1}\n",
     {"bad.yaml:4:26: parameter 'duration_s' of 'wait' has the wrong type, got 'x' (expected "
      "double)",
      "bad.yaml:5:7: unknown node type 'fial' (expected a registered node type; did you mean "
      "'fail'?)",
      "bad.yaml:6:20: parameter 'key' of 'check' must be a reference, got 'plain' (expected "
      "\"{name}\")"}},
