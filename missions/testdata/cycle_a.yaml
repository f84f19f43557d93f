# Includes cycle_b.yaml, which includes this file: an include cycle.
mission: cycle-a
tree: {subtree: {file: cycle_b.yaml}}
