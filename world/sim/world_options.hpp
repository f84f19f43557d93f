// The world file: every physical constant of the simulated apparatus
// (DESIGN.md section 1), with its default in-class and its unit in its name.
// missions/worlds/default.yaml documents each key. The easiest path:
//
//   WorldOptions opt = load_world_options("missions/worlds/default.yaml");
//   opt.target = {...};  opt.rig_start_deg = 3;         // scenario overrides
//   opt.noise = noise_profile(opt, "hardware_like");
//   auto world = SimWorld::create(opt);
//
// Bad data throws WorldFileError ("file:line:column: what (expected ...)").
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "world/model/chain.hpp"

namespace dock6d::world::sim {

// Bad world, noise or placement data. what() is "file:line:column: ...";
// a command line tool maps it to exit code 2. The world file is read with
// the strict reader of world/io/yaml_reader.hpp.
class WorldFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct PhysicsOptions {
  double step_s = 0.001;  // fixed step
  double gravity_m_s2 = 9.81;
  double erp = 0.2;              // joint error reduction per step
  double cfm = 1e-9;             // constraint force mixing (stiff)
  std::string stepper = "step";  // "step" (dWorldStep) or "quickstep"
  int quickstep_iterations = 50;
  double contact_soft_erp = 0.2;
  double contact_soft_cfm = 1e-6;
  double contact_surface_layer_m = 0.0005;
  int max_contacts_per_pair = 4;
};

struct TableOptions {
  Eigen::Vector2d size_m{2.0, 2.0};  // centred under the pivot
  double tilt_deg = 0;               // the table is not level: gravity leans
  double tilt_azimuth_deg = 0;       // direction (in the table plane) it leans to
  double friction = 0.6;             // Coulomb coefficient, target on table
};

// An angle range of the rig with more pivot friction (the paper's valleys).
struct FrictionValley {
  double center_deg = 0;
  double width_deg = 10;         // Gaussian sigma of the bump
  double extra_friction_nm = 0;  // added to static and kinetic at the centre
};

struct PivotOptions {
  double height_m = 0.45;              // H: pivot (and bar) above the table
  double static_friction_nm = 0.02;    // Coulomb, at rest
  double kinetic_friction_nm = 0.015;  // Coulomb, moving
  double viscous_nm_s = 0.002;
  double stick_speed_rad_s = 1e-3;  // below this the rig counts as at rest
  std::vector<FrictionValley> valleys;
};

struct BarOptions {
  double half_length_m = 0.5;  // R: pivot to each end
  double mass_kg = 0.3;
  double section_m = 0.02;  // square cross-section (for drawing and inertia)
};

// System A: one module carrying a reaction wheel (a dumbbell), spin axis
// parallel to the pivot.
struct SystemAOptions {
  double module_mass_kg = 0.5;
  Eigen::Vector3d module_size_m{0.168, 0.084, 0.084};
  double wheel_mass_kg = 0.4;
  double wheel_radius_m = 0.08;       // dumbbell masses from the axis: I = m r^2
  double wheel_max_speed_rad_s = 30;  // one direction only: [0, max]
  double wheel_max_torque_nm = 0.5;   // motor torque limit
  double wheel_start_speed_rad_s = 0;
};

struct ArmOptions {
  std::string chain_file;                  // resolved against the world file's folder
  model::Chain chain;                      // loaded from chain_file
  std::vector<double> initial_joints_deg;  // empty: all zero
  double servo_gain_1_s = 30;              // position servo: speed = gain * error
  double self_friction = 0.6;              // arm links on target or table
};

struct TargetModuleOptions {
  std::string module_file;                           // resolved against the world file's folder
  model::ModuleSpec module;                          // loaded from module_file
  int tag_id = 0;                                    // tag36h11
  double tag_size_m = 0.04;                          // edge of the black square (AprilTag's "size")
  Eigen::Vector2d tag_center_in_dock_m{0.017, 0.0};  // on the top face, dock frame x/y
  double tag_yaw_deg = 0;                            // tag rotation about the dock normal
  double marker_size_m = 0.024;                      // neon-green square
  Eigen::Vector2d marker_center_in_dock_m{-0.026, 0.0};
  double friction = 0.6;
};

// Where the target stands (upright on its dock B, dock A facing up): on the
// table (position_m is its bottom-face centre, z normally 0; rpy_deg turns
// it, R = Rz(yaw) Ry(pitch) Rx(roll)) or on a wedge (C-3): the wedge's
// bottom centre is at position_m, its slope rises by wedge_angle_deg along
// the yaw direction, and the target stands on the middle of the slope (on a
// wedge only the yaw of rpy_deg counts).
struct TargetPlacement {
  Eigen::Vector3d position_m{0.5, 0.0, 0.0};
  Eigen::Vector3d rpy_deg{0, 0, 0};
  bool on_wedge = false;
  double wedge_angle_deg = 15;
  Eigen::Vector2d wedge_footprint_m{0.20, 0.16};  // length (along the slope's rise), width
};

// A target module of a world with several (the world's or a scenario's
// `targets:` list): the same module (target_module), its own tag and place.
// The first entry of a list is WorldOptions::target_module.tag_id and
// WorldOptions::target; the others are WorldOptions::more_targets.
struct TargetEntry {
  int tag_id = 0;  // tag36h11, unique in the list
  TargetPlacement placement;
};

struct DockEnvelope {
  double lateral_m = 0.004;  // dock centre off the other dock's axis
  double axial_m = 0.003;    // gap along the axis
  double angular_deg = 4;    // tilt between the dock normals
  double twist_deg = 8;      // twist about the normal, modulo symmetry_deg
  double symmetry_deg = 90;  // SINGO is genderless, four-fold
};

struct CameraOptions {
  int width_px = 640;
  int height_px = 480;
  double hfov_deg = 65;                           // used when fx is 0
  double fx = 0, fy = 0, cx = 0, cy = 0;          // 0: from hfov and the image centre
  std::vector<double> distortion{0, 0, 0, 0, 0};  // k1 k2 p1 p2 k3 (true lens)
  double fps = 15;
  double near_m = 0.005;
};

// What makes the world imperfect. All random terms are drawn from the run's
// seed. `ideal` is all zero (the paper's noise-free simulation).
struct NoiseProfile {
  std::string name = "ideal";
  double encoder_noise_deg = 0;        // Gaussian sigma per reading
  double encoder_resolution_deg = 0;   // quantisation step (0: none)
  double backlash_deg = 0;             // gear play per joint (total)
  double wheel_speed_noise_rad_s = 0;  // sigma of the wheel speed reading
  double friction_variation = 0;       // relative sigma of the per-run pivot friction
  double friction_ripple_nm = 0;       // random angle-dependent pivot friction
  double table_tilt_deg = 0;           // extra tilt, random azimuth
  double pixel_noise_sigma = 0;        // grey levels
  double blur_sigma_px = 0;
  double exposure_gain = 1;     // image brightness factor
  double exposure_jitter = 0;   // relative sigma per frame
  double camera_latency_s = 0;  // frame delivered this late
  double frame_drop_probability = 0;
  double intrinsics_error = 0;          // relative sigma: nominal fx fy differ from true
  double target_placement_sigma_m = 0;  // target lies off its nominal place
  // Build errors: how this physical robot differs from its nominal model
  // (chain file, camera options). Drawn from WorldOptions::build_seed with
  // their own generator, never from the run's seed: one build seed is one
  // robot, the same in every run. Rotations and translations are Gaussian
  // per axis with sigma = size / sqrt(3) (the RMS of the whole error is the
  // size). All zero: the nominal robot, and nothing is drawn into a run.
  double build_camera_mount_deg = 0;  // camera in the end dock frame: rotation
  double build_camera_mount_m = 0;    // and translation
  double build_joint_offset_deg = 0;  // sigma: each encoder reads angle + offset
  double build_connection_deg = 0;    // each module-to-module mating off nominal
  double build_connection_m = 0;
  double build_focal_relative = 0;      // sigma: true fx, fy = nominal * (1 + e)
  double build_principal_point_px = 0;  // sigma: true cx, cy = nominal + e
  double build_k1_mean = 0;             // true k1 = nominal k1 + mean + sigma * N(0, 1)
  double build_k1_sigma = 0;
  bool has_build_errors() const {
    return build_camera_mount_deg != 0 || build_camera_mount_m != 0 ||
           build_joint_offset_deg != 0 || build_connection_deg != 0 || build_connection_m != 0 ||
           build_focal_relative != 0 || build_principal_point_px != 0 || build_k1_mean != 0 ||
           build_k1_sigma != 0;
  }
};

// A printed board of tag36h11 tags lying flat on the table, for calibrating
// the arm's camera (missions/calibrate.yaml). The grid is the one
// calibration/synthetic_dataset.hpp's make_tag_board lays out: ids from
// first_id row by row, board frame at the grid's centre with x right and y
// down as printed and z into the board (down into the table). Drawn only:
// it has no collision geometry (it is paper-thin; the calibration poses keep
// the arm above it).
struct CalibrationBoardOptions {
  int columns = 6;
  int rows = 4;
  double tag_size_m = 0.04;              // black-border edge
  double gap_m = 0.015;                  // between black borders
  int first_id = 10;                     // clear of the target's tag (id 0 by default)
  Eigen::Vector2d position_m{0.5, 0.0};  // the grid's centre on the table (x, y)
  double yaw_deg = 0;                    // the board's x axis from the table's x axis
  double margin_m = 0.02;                // white paper beyond the outer tags' black borders
  // The tag's centre (id first_id + r * columns + c) in the board frame.
  Eigen::Vector2d tag_center_m(int r, int c) const {
    const double pitch = tag_size_m + gap_m;
    return {(c - (columns - 1) / 2.0) * pitch, (r - (rows - 1) / 2.0) * pitch};
  }
};

struct WorldOptions {
  std::string source_file;  // the world file (for messages)
  std::uint64_t seed = 1;
  std::uint64_t build_seed = 1;  // draws the build errors (one seed: one physical robot)
  PhysicsOptions physics;
  TableOptions table;
  PivotOptions pivot;
  BarOptions bar;
  SystemAOptions system_a;
  ArmOptions arm;
  TargetModuleOptions target_module;
  TargetPlacement target;
  // The targets after the first of a `targets:` list (none: one target).
  // They stand on the table (never on a wedge) and are docked in any order:
  // the latch takes the one at the end dock.
  std::vector<TargetEntry> more_targets;
  double rig_start_deg = 0;
  DockEnvelope dock;
  CameraOptions camera;
  std::optional<CalibrationBoardOptions> calibration_board;  // none unless the file has one
  std::map<std::string, NoiseProfile> noise_profiles;        // always has ideal, hardware_like
  NoiseProfile noise;                                        // the active profile
};

// missions/worlds/default.yaml of the source tree.
std::string default_world_path();

// Loads a world file. Throws WorldFileError on bad data or a missing file.
WorldOptions load_world_options(const std::string& path);

// A named profile of the world file ("ideal", "hardware_like", ...).
// Throws WorldFileError naming the known profiles.
NoiseProfile noise_profile(const WorldOptions& world, const std::string& name);

// A scenario's `noise:` entry: a profile name, or a mapping of noise terms
// (optionally `base: NAME` to start from a named profile). `file` is for messages.
NoiseProfile noise_from_yaml(const WorldOptions& world, const YAML::Node& node,
                             const std::string& file);

// A named profile with some terms overridden (keys as in the world file's
// noise profiles). Throws WorldFileError on an unknown term or a bad value.
NoiseProfile noise_with_terms(const WorldOptions& world, const std::string& profile,
                              const std::map<std::string, double>& terms);

// The names of the noise terms (the keys of a noise profile), in file order.
const std::vector<std::string>& noise_term_names();

// A scenario's `target:` entry: {position_m, rpy_deg, on_wedge, wedge_angle_deg}.
TargetPlacement target_from_yaml(const YAML::Node& node, const std::string& file,
                                 TargetPlacement defaults = {});

// A `targets:` list (world or scenario file): a non-empty list of
// {tag_id, position_m, rpy_deg} mappings; the first may also stand on a
// wedge (on_wedge, wedge_angle_deg, wedge_footprint_m). Placements start
// from `defaults` (the first entry) or the defaults' wedge-free copy.
// Throws io::YamlError (file:line:column) for a bad entry, a duplicate tag
// id or two footprints that overlap (see target_footprint_radius_m).
std::vector<TargetEntry> target_list_from_yaml(const YAML::Node& node, const std::string& file,
                                               const TargetPlacement& defaults = {});

// The radius of the circle on the table a target stands in: a standing
// module's 84 mm square at any yaw (0.06 m), or its wedge's footprint. Two
// targets of a list overlap when their centres are closer than the sum.
double target_footprint_radius_m(const TargetPlacement& placement);

// The calibration board's frame in the table frame (see CalibrationBoardOptions).
Eigen::Isometry3d board_in_table(const CalibrationBoardOptions& board);

// The calibration board's tag ids (none without a board).
std::vector<int> board_tag_ids(const WorldOptions& world);

// The true pinhole matrix entries from CameraOptions (fx from hfov when 0).
struct PinholeModel {
  double fx, fy, cx, cy;
};
PinholeModel pinhole(const CameraOptions& camera);

}  // namespace dock6d::world::sim
