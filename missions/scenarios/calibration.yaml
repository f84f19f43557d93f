# The calibration setting (missions/calibrate.yaml, with the world
# missions/worlds/calibration_board.yaml): the tag board lies under the arm's
# start pose, the target module stands aside, out of the camera's view, and
# the rig starts at 0. The robot is a built one (noise hardware_built: build
# errors drawn from the build seed, --build-seed N).
scenarios:
  - name: calibration
    category: calibration
    target: {position_m: [0.5, 0.45, 0.0], rpy_deg: [0, 0, 0]}
    rig_start_deg: 0.0
    noise: hardware_built
    runs: 1
    time_limit_s: 600          # 30 poses, each settled and read for 8 s (missions/calibrate.yaml)
    seed: 1
  # The same robot with servos without gear play (hardware_built but
  # backlash_deg 0): what the solve reaches when the encoders see the links.
  - name: no-gear-play
    category: calibration
    target: {position_m: [0.5, 0.45, 0.0], rpy_deg: [0, 0, 0]}
    rig_start_deg: 0.0
    noise: {base: hardware_built, backlash_deg: 0}
    runs: 1
    time_limit_s: 600          # 30 poses, each settled and read for 8 s (missions/calibrate.yaml)
    seed: 1
