# A world with two target modules (issue 20's second module): the default
# apparatus (default.yaml, whose comments give every key's meaning) with a
# `targets:` list instead of `target:`. The first module (tag 0) stands
# where the default world's target does, under the arm at rig angle 0; the
# second (tag 1) stands on the other side of the arm's circle, where the
# rig finds it by searching on after the first is aggregated.
# missions/dock_aggregate_twice.yaml docks and aggregates them in turn.
seed: 1                          # run seed: ODE's generator and every noise stream
build_seed: 1                    # draws the build errors (noise terms build_*): one build seed
                                 # is one physical robot, the same in every run seed

physics:
  step_s: 0.001                  # fixed step (1 kHz)
  gravity_m_s2: 9.81
  erp: 0.2                       # joint error reduction per step
  cfm: 1.0e-7                    # constraint force mixing (stiff joints)
  stepper: step                  # step (dWorldStep, exact LCP: servos, contacts) | quickstep
  quickstep_iterations: 50       # only for quickstep
  contact_soft_erp: 0.2
  contact_soft_cfm: 1.0e-6
  contact_surface_layer_m: 0.0005
  max_contacts_per_pair: 4

table:
  size_m: [2.0, 2.0]             # drawn size, centred under the pivot (collision: infinite plane)
  tilt_deg: 0.0                  # the table is not level: gravity leans by this much ...
  tilt_azimuth_deg: 0.0          # ... towards this direction of the table plane
  friction: 0.6                  # Coulomb coefficient with the target

pivot:
  height_m: 0.48                 # H: pivot axis (and bar) above the table
  static_friction_nm: 0.02       # Coulomb friction at rest (hinge motor, zero speed)
  kinetic_friction_nm: 0.015     # Coulomb friction while turning
  viscous_nm_s: 0.002            # viscous friction
  stick_speed_rad_s: 0.001       # below this rate the rig counts as at rest
  valleys: []                    # angle ranges needing more force: [{center_deg, width_deg (sigma), extra_friction_nm}]

bar:
  half_length_m: 0.5             # R: pivot to each end (bar length 2R)
  mass_kg: 0.3
  section_m: 0.02                # square cross-section

system_a:                        # one module with the reaction wheel, at angle 180 deg
  module_mass_kg: 0.5
  module_size_m: [0.168, 0.084, 0.084]
  wheel_mass_kg: 0.4             # a dumbbell ...
  wheel_radius_m: 0.08           # ... with its masses this far from the axis: I = m r^2 = 2.56e-3 kg m^2
  wheel_max_speed_rad_s: 30      # one direction only: commands clamp to [0, max]
  wheel_max_torque_nm: 0.5       # speed-driven motor's torque limit
  wheel_start_speed_rad_s: 0

arm:                             # system B, hanging from the bar end
  chain_file: ../../world/data/arm_2modules.yaml   # relative to this file
  # Start (search) pose: the arm folded into a Z with the end dock facing
  # down 0.33 m over the table; the camera looks down from 0.18 m over the
  # target's top. (All zero hangs straight down to 0.134 m, into the target.)
  initial_joints_deg: [-60, 0, 85, 60, 0, -85]
  servo_gain_1_s: 30             # position servo: speed = gain * error, within the joint's limits
  friction: 0.6                  # arm links on target or table

target_module:                   # target C: stands on its dock B, dock A facing up
  module_file: ../../world/data/superbot_module.yaml
  tag_size_m: 0.04               # edge of the black square (AprilTag's tag size)
  tag_center_in_dock_m: [0.017, 0.0]     # on the top face, in dock A's frame (x, y)
  tag_yaw_deg: 0                 # tag turned about the dock normal
  marker_size_m: 0.024           # neon-green square for the coarse search
  marker_center_in_dock_m: [-0.026, 0.0]
  friction: 0.6

targets:                         # each module: its own tag (tag36h11) and place
  - {tag_id: 0, position_m: [0.5, 0.0, 0.0], rpy_deg: [0, 0, 0]}
  - {tag_id: 1, position_m: [0.354, -0.354, 0.0], rpy_deg: [0, 0, -45]}

rig_start_deg: 0.0               # the rig's starting angle

dock:                            # SINGO capture envelope
  lateral_m: 0.004               # target dock centre off the end dock's axis
  axial_m: 0.003                 # gap along the axis
  angular_deg: 4.0               # tilt between the dock normals
  twist_deg: 8.0                 # twist about the normal, modulo symmetry_deg
  symmetry_deg: 90               # genderless, four-fold

camera:                          # on the end dock (mount: the chain file's camera_in_end_dock)
  width_px: 640
  height_px: 480
  hfov_deg: 65                   # gives fx when fx is 0
  fx: 0                          # 0: from hfov_deg
  fy: 0                          # 0: fx
  cx: 0                          # 0: image centre ((width-1)/2, OpenCV's pixel-centre convention)
  cy: 0
  distortion: [0, 0, 0, 0, 0]    # k1 k2 p1 p2 k3 of the true lens (nominal = true)
  fps: 15
  near_m: 0.005

# Noise profiles. `ideal` is all zero (the paper's noise-free simulation).
# A profile lists the terms it sets; `base: NAME` starts from another profile.
noise_profiles:
  hardware_like:
    encoder_noise_deg: 0.15        # Gaussian sigma per reading
    encoder_resolution_deg: 0.088  # 12-bit encoder
    backlash_deg: 0.5              # gear play per joint (encoder on the motor side)
    wheel_speed_noise_rad_s: 0.05
    friction_variation: 0.2        # per-run pivot friction scale, relative sigma
    friction_ripple_nm: 0.004      # random angle-dependent pivot friction
    table_tilt_deg: 0.3            # extra tilt, random direction
    pixel_noise_sigma: 3           # grey levels
    blur_sigma_px: 0.6
    exposure_gain: 1.0
    exposure_jitter: 0.05          # relative sigma per frame
    camera_latency_s: 0.05         # frames arrive this late
    frame_drop_probability: 0.03
    intrinsics_error: 0.01         # nominal fx, fy off by this relative sigma
    target_placement_sigma_m: 0.0
    # Build errors (all profiles but hardware_built leave them 0: the robot
    # is exactly its nominal model). How this physical robot differs from
    # the chain file and the camera section, drawn from build_seed with a
    # generator of its own (never the run's seed). Rotations and
    # translations: Gaussian per axis, sigma = size / sqrt(3) (RMS = size).
    build_camera_mount_deg: 0      # the camera in the end dock frame: rotation ...
    build_camera_mount_m: 0        # ... and translation
    build_joint_offset_deg: 0      # sigma of each joint's zero: the encoder reads angle + offset
    build_connection_deg: 0        # each module-to-module connection off the nominal mating
    build_connection_m: 0
    build_focal_relative: 0        # sigma: true fx, fy = nominal * (1 + e), each
    build_principal_point_px: 0    # sigma: true cx, cy = nominal + e, each
    build_k1_mean: 0               # true k1 = nominal k1 + mean + sigma * N(0, 1)
    build_k1_sigma: 0
  # hardware_like plus build errors of a realistic size for a hand-built
  # SuperBot arm with a board camera (what `dock6d calibrate` is for).
  hardware_built:
    base: hardware_like
    build_camera_mount_deg: 1.5    # a board camera screwed to a printed bracket: ~1-2 deg of tilt
    build_camera_mount_m: 0.003    # and a few mm of placement (hole play, bracket tolerance)
    build_joint_offset_deg: 1.0    # servo horn spline (25 teeth: 14 deg a tooth) set by eye: ~1 deg
    build_connection_m: 0.0005     # SINGO docks: pins centre the faces to ~0.5 mm ...
    build_connection_deg: 0.5      # ... and ~0.5 deg of seating tilt
    build_focal_relative: 0.02     # a cheap M12 lens' focal length off its datasheet by ~2 %
    build_principal_point_px: 8.0  # sensor-to-lens centring: ~8 px at 640 x 480
    build_k1_mean: -0.08           # wide lens: barrel distortion the nominal model leaves out ...
    build_k1_sigma: 0.04           # ... varying from lens to lens
noise: ideal                     # the active profile: a name or a mapping of terms
