# Broken on purpose: `dock6d validate` must list both problems and exit 2.
mission: broken
tree:
  sequence:
    - wait: {duration_s: soon}
    - serch: {}
