# A part of a docking mission, for inclusion with `subtree` (missions/README.md):
# find the marker by turning the rig, centre it, and locate the target dock
# from its tag into `pose`. Include it with
#   subtree: {file: locate_target.yaml, remap: {pose: "{target}"}}
mission: locate-target
description: Search, centre and locate the target dock (a subtree)
tree:
  sequence:
    - search: {direction: 1}
    - center: {mode: jump, delta_px: 12}
    - locate: {out: pose, samples: 6}
