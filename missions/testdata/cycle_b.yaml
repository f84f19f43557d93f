mission: cycle-b
tree: {subtree: {file: cycle_a.yaml}}
