mission: t
tree:
  sequence:
    - wait: {duration_s: x}
    - fial: {code: a}
    - check: {key: plain, op: eq, value: 1}
    - wait: {duration_s: {dt}}
    - state_machine: {initial: q, states: {a: {tree: {wait: {duration_s: 1}}, on: {success: zz}}}}
