mission: outer
blackboard: {max: 2}
tree:
  sequence:
    - subtree: {file: inner.yaml, remap: {limit: "{max}", result: "{answer}"}}
    - check: {key: "{answer}", op: eq, value: 7}
    - subtree: {file: loop.yaml}
#file inner.yaml
mission: inner
blackboard: {own: 7}
tree:
  sequence:
    - check: {key: "{limit}", op: le, value: 2}
    - set: {key: result, value: "{own}"}
#file loop.yaml
mission: loop
tree: {retry: {attempts: 2, child: {subtree: {file: main.yaml}}}}
