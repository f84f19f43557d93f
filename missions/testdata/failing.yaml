# Fails on purpose: `dock6d run` must exit 1 with the reason (tests/executive/cli_test.cpp).
mission: failing
tree:
  sequence:
    - wait: {duration_s: 0.2}
    - fail: {code: target_lost, message: "tag 3 left the view"}
