# A 5 deg encoder offset on joint 2. The arm goes 5 deg off where the skills
# send it: a move into the target stalls (arm_stalled, C-1 near, seed 1001,
# eighth session), or the lift checks the joints and fails (lift_failed).
faults:
  - {type: encoder_offset, joint: 2, offset_deg: 5}
expect: {outcome: stopped, reason: [arm_stalled, lift_failed], within_s: 300}
