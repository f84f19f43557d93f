# Executive-only demo: no robot, just the built-in nodes, but the same
# control structure a docking mission has. A state machine searches for a
# "target" that is only found on the third look (a counter on the
# blackboard), recovers from target_lost by "re-searching", then runs a
# timed dock attempt in parallel with a monitor, and finishes.
# Run: dock6d run missions/demo_executive.yaml --out /tmp/demo
mission: demo-executive
description: Search with recovery, a timed dock attempt and a monitor, no robot
tick_period_s: 0.1
max_time_s: 60
blackboard:
  looks: 0
  tag_id: 3
  battery: 0.9
tree:
  sequence:
    - log: {message: "looking for tag {tag_id}"}
    - state_machine:
        initial: seek
        states:
          seek:
            tree:
              recover:
                attempts: 5
                child:
                  sequence:
                    - increment: {key: looks}
                    - wait: {duration_s: 0.5}
                    - fallback:
                        - check: {key: "{looks}", op: ge, value: 3}
                        - fail: {code: target_lost, message: "tag not in view"}
                on:
                  target_lost:
                    sequence:
                      - log: {level: warn, message: "target lost after {looks} looks: {failure_message}"}
                      - wait: {duration_s: 0.3}
            on: {success: attach, failure: FAILURE}
          attach:
            tree:
              parallel:
                success_threshold: 1
                failure_threshold: 1
                children:
                  - timeout:
                      timeout_s: 5
                      child:
                        sequence:
                          - wait: {duration_s: 1.2}
                          - set: {key: docked, value: true}
                  - reactive_sequence:
                      - check: {key: "{battery}", op: gt, value: 0.2}
                      - wait: {duration_s: 30}
            on: {success: SUCCESS, timeout: seek}
    - check: {key: "{docked}", op: eq, value: true}
    - log: {message: "docked with tag {tag_id} after {looks} looks"}
