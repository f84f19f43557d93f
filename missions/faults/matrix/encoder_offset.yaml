# A 5 deg encoder offset on joint 2 (the lift checks the joints and fails
# with lift_failed).
faults:
  - {type: encoder_offset, joint: 2, offset_deg: 5}
expect: {outcome: stopped, reason: lift_failed, within_s: 300}
