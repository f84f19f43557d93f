// Loads the world file (see missions/worlds/default.yaml for every key).
#include "world/sim/world_options.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>

#include "world/io/rethrow_as.hpp"
#include "world/io/yaml_reader.hpp"
#include "world/sim/chain_files.hpp"

namespace dock6d::world::sim {
namespace {

namespace fs = std::filesystem;
using io::MapReader;
using io::Range;

void read_physics(MapReader r, PhysicsOptions& p) {
  r.get("step_s", p.step_s, Range::in(1e-5, 0.01));
  r.get("gravity_m_s2", p.gravity_m_s2, Range::in(0, 100));
  r.get("erp", p.erp, Range::in(0, 1));
  r.get("cfm", p.cfm, Range::in(0, 1));
  r.get("stepper", p.stepper, std::vector<std::string>{"step", "quickstep"});
  r.get("quickstep_iterations", p.quickstep_iterations, Range::in(1, 10000));
  r.get("contact_soft_erp", p.contact_soft_erp, Range::in(0, 1));
  r.get("contact_soft_cfm", p.contact_soft_cfm, Range::in(0, 1));
  r.get("contact_surface_layer_m", p.contact_surface_layer_m, Range::in(0, 0.01));
  r.get("max_contacts_per_pair", p.max_contacts_per_pair, Range::in(1, 32));
  r.finish();
}

void read_table(MapReader r, TableOptions& t) {
  r.get("size_m", t.size_m);
  r.get("tilt_deg", t.tilt_deg, Range::in(-10, 10));
  r.get("tilt_azimuth_deg", t.tilt_azimuth_deg);
  r.get("friction", t.friction, Range::in(0, 10));
  r.finish();
}

void read_pivot(MapReader r, PivotOptions& p) {
  r.get("height_m", p.height_m, Range::in(0.05, 5));
  r.get("static_friction_nm", p.static_friction_nm, Range::in(0, 10));
  r.get("kinetic_friction_nm", p.kinetic_friction_nm, Range::in(0, 10));
  r.get("viscous_nm_s", p.viscous_nm_s, Range::in(0, 10));
  r.get("stick_speed_rad_s", p.stick_speed_rad_s, Range::in(0, 1));
  if (const YAML::Node v = r.node("valleys")) {
    if (!v.IsSequence())
      r.fail(v,
             "'pivot.valleys' must be a list (expected entries {center_deg, width_deg, "
             "extra_friction_nm})");
    p.valleys.clear();
    for (std::size_t i = 0; i < v.size(); ++i) {
      MapReader vr(v[i], r.file(), fmt::format("pivot.valleys[{}]", i));
      FrictionValley fv;
      vr.get("center_deg", fv.center_deg);
      vr.get("width_deg", fv.width_deg, Range::in(1e-3, 360));
      vr.get("extra_friction_nm", fv.extra_friction_nm, Range::in(0, 10));
      vr.finish();
      p.valleys.push_back(fv);
    }
  }
  if (p.kinetic_friction_nm > p.static_friction_nm)
    r.fail(r.self(),
           fmt::format(
               "kinetic_friction_nm {} exceeds static_friction_nm {} (expected kinetic <= static)",
               p.kinetic_friction_nm, p.static_friction_nm));
  r.finish();
}

void read_bar(MapReader r, BarOptions& b) {
  r.get("half_length_m", b.half_length_m, Range::in(0.05, 5));
  r.get("mass_kg", b.mass_kg, Range::in(1e-3, 100));
  r.get("section_m", b.section_m, Range::in(1e-3, 1));
  r.finish();
}

void read_system_a(MapReader r, SystemAOptions& a) {
  r.get("module_mass_kg", a.module_mass_kg, Range::in(1e-3, 100));
  r.get("module_size_m", a.module_size_m);
  r.get("wheel_mass_kg", a.wheel_mass_kg, Range::in(1e-3, 100));
  r.get("wheel_radius_m", a.wheel_radius_m, Range::in(1e-3, 1));
  r.get("wheel_max_speed_rad_s", a.wheel_max_speed_rad_s, Range::in(0, 10000));
  r.get("wheel_max_torque_nm", a.wheel_max_torque_nm, Range::in(0, 100));
  r.get("wheel_start_speed_rad_s", a.wheel_start_speed_rad_s, Range::in(0, 10000));
  if (a.wheel_start_speed_rad_s > a.wheel_max_speed_rad_s)
    r.fail(r.node("wheel_start_speed_rad_s"),
           fmt::format("wheel_start_speed_rad_s {} exceeds wheel_max_speed_rad_s {} (expected "
                       "start <= max)",
                       a.wheel_start_speed_rad_s, a.wheel_max_speed_rad_s));
  r.finish();
}

std::string resolve(const std::string& world_file, const std::string& rel) {
  if (rel.empty()) return rel;
  fs::path p(rel);
  if (p.is_absolute()) return rel;
  return (fs::path(world_file).parent_path() / p).lexically_normal().string();
}

void read_arm(MapReader r, ArmOptions& a) {
  r.get("chain_file", a.chain_file);
  r.get("initial_joints_deg", a.initial_joints_deg);
  r.get("servo_gain_1_s", a.servo_gain_1_s, Range::in(0.1, 1e4));
  r.get("friction", a.self_friction, Range::in(0, 10));
  r.finish();
}

void read_target_module(MapReader r, TargetModuleOptions& t) {
  r.get("module_file", t.module_file);
  r.get("tag_id", t.tag_id, Range::in(0, 586));
  r.get("tag_size_m", t.tag_size_m, Range::in(1e-3, 1));
  r.get("tag_center_in_dock_m", t.tag_center_in_dock_m);
  r.get("tag_yaw_deg", t.tag_yaw_deg);
  r.get("marker_size_m", t.marker_size_m, Range::in(0, 1));
  r.get("marker_center_in_dock_m", t.marker_center_in_dock_m);
  r.get("friction", t.friction, Range::in(0, 10));
  r.finish();
}

void read_dock(MapReader r, DockEnvelope& d) {
  r.get("lateral_m", d.lateral_m, Range::in(0, 0.1));
  r.get("axial_m", d.axial_m, Range::in(0, 0.1));
  r.get("angular_deg", d.angular_deg, Range::in(0, 90));
  r.get("twist_deg", d.twist_deg, Range::in(0, 180));
  r.get("symmetry_deg", d.symmetry_deg, Range::in(1, 360));
  r.finish();
}

void read_calibration_board(MapReader r, CalibrationBoardOptions& b) {
  r.get("columns", b.columns, Range::in(1, 40));
  r.get("rows", b.rows, Range::in(1, 40));
  r.get("tag_size_m", b.tag_size_m, Range::in(1e-3, 1));
  r.get("gap_m", b.gap_m, Range::in(0, 1));
  r.get("first_id", b.first_id, Range::in(0, 586));
  r.get("position_m", b.position_m);
  r.get("yaw_deg", b.yaw_deg, Range::in(-360, 360));
  r.get("margin_m", b.margin_m, Range::in(0, 1));
  if (b.first_id + b.columns * b.rows > 587)
    r.fail(r.node("first_id"),
           fmt::format("'first_id' {} with {} x {} tags runs past tag36h11's last id 586 "
                       "(expected first_id + columns * rows <= 587)",
                       b.first_id, b.columns, b.rows));
  r.finish();
}

void read_camera(MapReader r, CameraOptions& c) {
  r.get("width_px", c.width_px, Range::in(16, 8192));
  r.get("height_px", c.height_px, Range::in(16, 8192));
  r.get("hfov_deg", c.hfov_deg, Range::in(1, 170));
  r.get("fx", c.fx, Range::in(0, 1e6));
  r.get("fy", c.fy, Range::in(0, 1e6));
  r.get("cx", c.cx, Range::in(0, 1e6));
  r.get("cy", c.cy, Range::in(0, 1e6));
  if (r.get("distortion", c.distortion) && !c.distortion.empty() && c.distortion.size() != 5)
    r.fail(r.node("distortion"),
           fmt::format("'camera.distortion' has {} coefficients (expected 5: k1 k2 p1 p2 k3)",
                       c.distortion.size()));
  r.get("fps", c.fps, Range::in(0.1, 1000));
  r.get("near_m", c.near_m, Range::in(1e-4, 1));
  r.finish();
}

struct NoiseTerm {
  const char* key;
  double NoiseProfile::*member;
  double min, max;
};

constexpr NoiseTerm kNoiseTerms[] = {
    {"encoder_noise_deg", &NoiseProfile::encoder_noise_deg, 0, 10},
    {"encoder_resolution_deg", &NoiseProfile::encoder_resolution_deg, 0, 10},
    {"backlash_deg", &NoiseProfile::backlash_deg, 0, 10},
    {"wheel_speed_noise_rad_s", &NoiseProfile::wheel_speed_noise_rad_s, 0, 100},
    {"friction_variation", &NoiseProfile::friction_variation, 0, 1},
    {"friction_ripple_nm", &NoiseProfile::friction_ripple_nm, 0, 1},
    {"table_tilt_deg", &NoiseProfile::table_tilt_deg, 0, 10},
    {"pixel_noise_sigma", &NoiseProfile::pixel_noise_sigma, 0, 100},
    {"blur_sigma_px", &NoiseProfile::blur_sigma_px, 0, 20},
    {"exposure_gain", &NoiseProfile::exposure_gain, 0.01, 10},
    {"exposure_jitter", &NoiseProfile::exposure_jitter, 0, 1},
    {"camera_latency_s", &NoiseProfile::camera_latency_s, 0, 2},
    {"frame_drop_probability", &NoiseProfile::frame_drop_probability, 0, 1},
    {"intrinsics_error", &NoiseProfile::intrinsics_error, 0, 0.5},
    {"target_placement_sigma_m", &NoiseProfile::target_placement_sigma_m, 0, 1},
    {"build_camera_mount_deg", &NoiseProfile::build_camera_mount_deg, 0, 30},
    {"build_camera_mount_m", &NoiseProfile::build_camera_mount_m, 0, 0.05},
    {"build_joint_offset_deg", &NoiseProfile::build_joint_offset_deg, 0, 30},
    {"build_connection_deg", &NoiseProfile::build_connection_deg, 0, 10},
    {"build_connection_m", &NoiseProfile::build_connection_m, 0, 0.01},
    {"build_focal_relative", &NoiseProfile::build_focal_relative, 0, 0.5},
    {"build_principal_point_px", &NoiseProfile::build_principal_point_px, 0, 100},
    {"build_k1_mean", &NoiseProfile::build_k1_mean, -1, 1},
    {"build_k1_sigma", &NoiseProfile::build_k1_sigma, 0, 1},
};

void read_noise(MapReader r, NoiseProfile& n) {
  for (const auto& t : kNoiseTerms) r.get(t.key, n.*(t.member), Range::in(t.min, t.max));
  r.finish();
}

std::vector<std::string> profile_names(const WorldOptions& world) {
  std::vector<std::string> names;
  for (const auto& kv : world.noise_profiles) names.push_back(kv.first);
  return names;
}

NoiseProfile hardware_like_defaults() {
  NoiseProfile n;
  n.name = "hardware_like";
  n.encoder_noise_deg = 0.15;
  n.encoder_resolution_deg = 0.088;  // 12-bit
  n.backlash_deg = 0.5;
  n.wheel_speed_noise_rad_s = 0.05;
  n.friction_variation = 0.2;
  n.friction_ripple_nm = 0.004;
  n.table_tilt_deg = 0.3;
  n.pixel_noise_sigma = 3;
  n.blur_sigma_px = 0.6;
  n.exposure_gain = 1.0;
  n.exposure_jitter = 0.05;
  n.camera_latency_s = 0.05;
  n.frame_drop_probability = 0.03;
  n.intrinsics_error = 0.01;
  n.target_placement_sigma_m = 0.0;
  return n;
}

}  // namespace

PinholeModel pinhole(const CameraOptions& c) {
  PinholeModel m;
  m.fx = c.fx > 0 ? c.fx : 0.5 * c.width_px / std::tan(0.5 * c.hfov_deg * M_PI / 180.0);
  m.fy = c.fy > 0 ? c.fy : m.fx;
  m.cx = c.cx > 0 ? c.cx : 0.5 * (c.width_px - 1);
  m.cy = c.cy > 0 ? c.cy : 0.5 * (c.height_px - 1);
  return m;
}

const std::vector<std::string>& noise_term_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& t : kNoiseTerms) v.emplace_back(t.key);
    return v;
  }();
  return names;
}

NoiseProfile noise_profile(const WorldOptions& world, const std::string& name) {
  const auto it = world.noise_profiles.find(name);
  if (it != world.noise_profiles.end()) return it->second;
  const auto known = profile_names(world);
  throw WorldFileError(fmt::format("{}: unknown noise profile '{}' (expected one of: {}{})",
                                   world.source_file, name, fmt::join(known, ", "),
                                   io::did_you_mean_hint(name, known)));
}

namespace {

NoiseProfile read_noise_node(const WorldOptions& world, const YAML::Node& node,
                             const std::string& file) {
  if (node.IsScalar()) {
    const auto it = world.noise_profiles.find(node.Scalar());
    if (it != world.noise_profiles.end()) return it->second;
    const auto known = profile_names(world);
    io::fail(file, node,
             fmt::format("unknown noise profile '{}' (expected one of: {}, or a mapping{})",
                         node.Scalar(), fmt::join(known, ", "),
                         io::did_you_mean_hint(node.Scalar(), known)));
  }
  if (!node.IsMap())
    io::fail(file, node,
             "noise must be a profile name or a mapping of noise terms (expected e.g. noise: "
             "hardware_like or noise: {base: hardware_like, blur_sigma_px: 1})");
  MapReader r(node, file, "noise");
  NoiseProfile n;
  for (const char* key : {"base", "profile"})  // both spellings start from a named profile
    if (const YAML::Node base = r.node(key)) n = read_noise_node(world, base, file);
  n.name = "custom";
  read_noise(std::move(r), n);
  return n;
}

TargetPlacement read_target(const YAML::Node& node, const std::string& file, TargetPlacement t) {
  MapReader r(node, file, "target");
  r.get("position_m", t.position_m);
  r.get("rpy_deg", t.rpy_deg);
  r.get("on_wedge", t.on_wedge);
  r.get("wedge_angle_deg", t.wedge_angle_deg, Range::in(0, 60));
  r.get("wedge_footprint_m", t.wedge_footprint_m);
  r.finish();
  return t;
}

// One entry of a `targets:` list.
TargetEntry read_target_entry(const YAML::Node& node, const std::string& file, std::size_t i,
                              TargetPlacement t) {
  const std::string name = fmt::format("targets[{}]", i);
  if (!node.IsMap())
    io::fail(file, node,
             fmt::format("'{}' must be a mapping (expected {{tag_id: 1, position_m: [x, y, z], "
                         "rpy_deg: [r, p, y]}})",
                         name));
  MapReader r(node, file, name);
  TargetEntry e;
  r.required("tag_id");
  r.get("tag_id", e.tag_id, Range::in(0, 586));
  r.required("position_m");
  r.get("position_m", t.position_m);
  r.get("rpy_deg", t.rpy_deg);
  if (i == 0) {
    r.get("on_wedge", t.on_wedge);
    r.get("wedge_angle_deg", t.wedge_angle_deg, Range::in(0, 60));
    r.get("wedge_footprint_m", t.wedge_footprint_m);
  } else {
    for (const char* key : {"on_wedge", "wedge_angle_deg", "wedge_footprint_m"})
      if (r.has(key))
        r.fail(r.node(key), fmt::format("'{}.{}': only the first target may stand on a wedge "
                                        "(expected the wedge keys in targets[0])",
                                        name, key));
  }
  r.finish();
  e.placement = t;
  return e;
}

std::vector<TargetEntry> read_target_list(const YAML::Node& node, const std::string& file,
                                          const TargetPlacement& defaults) {
  if (!node.IsSequence() || node.size() == 0)
    io::fail(file, node,
             "'targets' must be a non-empty list (expected e.g. targets: [{tag_id: 0, "
             "position_m: [0.5, 0, 0]}, {tag_id: 1, position_m: [0.3, 0.4, 0]}])");
  TargetPlacement later = defaults;
  later.on_wedge = false;
  std::vector<TargetEntry> list;
  for (std::size_t i = 0; i < node.size(); ++i) {
    TargetEntry e = read_target_entry(node[i], file, i, i == 0 ? defaults : later);
    for (std::size_t j = 0; j < list.size(); ++j) {
      if (list[j].tag_id == e.tag_id)
        io::fail(file, node[i]["tag_id"],
                 fmt::format("'targets[{}].tag_id' {} is also targets[{}]'s (expected a tag id of "
                             "its own for each target)",
                             i, e.tag_id, j));
      const double d = (e.placement.position_m - list[j].placement.position_m).head<2>().norm();
      const double need =
          target_footprint_radius_m(e.placement) + target_footprint_radius_m(list[j].placement);
      if (d < need)
        io::fail(file, node[i]["position_m"],
                 fmt::format("'targets[{}]' overlaps targets[{}]: their centres are {:.3f} m "
                             "apart on the table (expected at least {:.3f} m)",
                             i, j, d, need));
    }
    list.push_back(e);
  }
  return list;
}

}  // namespace

double target_footprint_radius_m(const TargetPlacement& t) {
  if (t.on_wedge) return 0.5 * t.wedge_footprint_m.norm();
  return 0.06;
}

std::vector<TargetEntry> target_list_from_yaml(const YAML::Node& node, const std::string& file,
                                               const TargetPlacement& defaults) {
  return read_target_list(node, file, defaults);
}

NoiseProfile noise_from_yaml(const WorldOptions& world, const YAML::Node& node,
                             const std::string& file) {
  return io::rethrow_as<WorldFileError>([&] { return read_noise_node(world, node, file); });
}

NoiseProfile noise_with_terms(const WorldOptions& world, const std::string& profile,
                              const std::map<std::string, double>& terms) {
  NoiseProfile n = noise_profile(world, profile);
  if (!terms.empty()) n.name = profile + "+custom";
  for (const auto& [key, value] : terms) {
    const NoiseTerm* term = nullptr;
    for (const auto& t : kNoiseTerms)
      if (key == t.key) term = &t;
    if (!term)
      throw WorldFileError(fmt::format("{}: unknown noise term '{}' (expected one of: {}{})",
                                       world.source_file, key, fmt::join(noise_term_names(), ", "),
                                       io::did_you_mean_hint(key, noise_term_names())));
    const Range range = Range::in(term->min, term->max);
    if (!range.contains(value)) {
      const std::string_view unit = io::unit_of(key).symbol;
      throw WorldFileError(fmt::format("{}: noise term '{}' is {}{}{} (expected {}{})",
                                       world.source_file, key, value, unit.empty() ? "" : " ", unit,
                                       range.describe(),
                                       unit.empty() ? "" : fmt::format(" ({})", unit)));
    }
    n.*(term->member) = value;
  }
  return n;
}

TargetPlacement target_from_yaml(const YAML::Node& node, const std::string& file,
                                 TargetPlacement t) {
  return io::rethrow_as<WorldFileError>([&] { return read_target(node, file, t); });
}

Eigen::Isometry3d board_in_table(const CalibrationBoardOptions& b) {
  // Lying face up: its z (into the board) points down into the table.
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = Eigen::Vector3d(b.position_m.x(), b.position_m.y(), 0.0002);
  p.linear() = (Eigen::AngleAxisd(b.yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return p;
}

std::vector<int> board_tag_ids(const WorldOptions& w) {
  std::vector<int> ids;
  if (!w.calibration_board) return ids;
  const CalibrationBoardOptions& b = *w.calibration_board;
  for (int i = 0; i < b.columns * b.rows; ++i) ids.push_back(b.first_id + i);
  return ids;
}

std::string default_world_path() {
  // The source tree's missions/worlds/ (CMake defines DOCK6D_SOURCE_DIR for
  // this file: __FILE__ may be relative under a compiler cache).
  return (fs::path(DOCK6D_SOURCE_DIR) / "missions" / "worlds" / "default.yaml")
      .lexically_normal()
      .string();
}

namespace {

WorldOptions read_world(const std::string& path) {
  const YAML::Node root = io::load_yaml_file(path, "world file");
  WorldOptions w;
  w.source_file = path;
  w.noise_profiles["ideal"] = NoiseProfile{};
  w.noise_profiles["hardware_like"] = hardware_like_defaults();
  if (root.IsNull()) return w;
  MapReader r(root, path, "", "the world file");
  r.get("seed", w.seed);
  r.get("build_seed", w.build_seed);
  if (auto n = r.node("physics")) read_physics(MapReader(n, path, "physics"), w.physics);
  if (auto n = r.node("table")) read_table(MapReader(n, path, "table"), w.table);
  if (auto n = r.node("pivot")) read_pivot(MapReader(n, path, "pivot"), w.pivot);
  if (auto n = r.node("bar")) read_bar(MapReader(n, path, "bar"), w.bar);
  if (auto n = r.node("system_a")) read_system_a(MapReader(n, path, "system_a"), w.system_a);
  if (auto n = r.node("arm")) read_arm(MapReader(n, path, "arm"), w.arm);
  if (auto n = r.node("target_module"))
    read_target_module(MapReader(n, path, "target_module"), w.target_module);
  if (auto n = r.node("target")) w.target = read_target(n, path, w.target);
  if (auto n = r.node("targets")) {
    if (r.has("target"))
      r.fail(n,
             "'targets' and 'target' in one world file (expected one of them: 'target' for "
             "one target, 'targets' for a list)");
    if (const YAML::Node tm = root["target_module"]; tm && tm.IsMap() && tm["tag_id"])
      r.fail(tm["tag_id"],
             "'target_module.tag_id' and 'targets' in one world file (expected the tag ids in "
             "the 'targets' list only)");
    const std::vector<TargetEntry> list = read_target_list(n, path, w.target);
    w.target_module.tag_id = list.front().tag_id;
    w.target = list.front().placement;
    w.more_targets.assign(list.begin() + 1, list.end());
  }
  r.get("rig_start_deg", w.rig_start_deg, Range::in(-360, 360));
  if (auto n = r.node("dock")) read_dock(MapReader(n, path, "dock"), w.dock);
  if (auto n = r.node("camera")) read_camera(MapReader(n, path, "camera"), w.camera);
  if (auto n = r.node("calibration_board")) {
    w.calibration_board.emplace();
    read_calibration_board(MapReader(n, path, "calibration_board"), *w.calibration_board);
  }
  if (auto n = r.node("noise_profiles")) {
    MapReader pr(n, path, "noise_profiles");
    for (const auto& kv : n) {
      const std::string name = kv.first.Scalar();
      NoiseProfile p = w.noise_profiles.count(name) ? w.noise_profiles[name] : NoiseProfile{};
      p.name = name;
      const YAML::Node body = pr.node(name);
      if (body.IsNull()) continue;
      MapReader br(body, path, "noise_profiles." + name, fmt::format("noise profile '{}'", name));
      if (const YAML::Node b = br.node("base")) {
        p = read_noise_node(w, b, path);
        p.name = name;
      }
      read_noise(std::move(br), p);
      w.noise_profiles[name] = p;
    }
    pr.finish();
  }
  const YAML::Node noise_node = r.node("noise");
  if (noise_node) {
    w.noise = read_noise_node(w, noise_node, path);
  } else {
    w.noise = w.noise_profiles["ideal"];
  }
  r.finish();

  if (!w.arm.chain_file.empty()) {
    const std::string f = resolve(path, w.arm.chain_file);
    w.arm.chain_file = f;
    w.arm.chain = load_arm_chain(f);
  }
  if (!w.target_module.module_file.empty()) {
    const std::string f = resolve(path, w.target_module.module_file);
    w.target_module.module_file = f;
    w.target_module.module = load_target_module(f);
  }
  if (!w.arm.initial_joints_deg.empty() &&
      static_cast<int>(w.arm.initial_joints_deg.size()) != w.arm.chain.dof())
    io::fail(path, root["arm"]["initial_joints_deg"],
             fmt::format("'arm.initial_joints_deg' has {} values but the chain has {} joints "
                         "(expected one per joint)",
                         w.arm.initial_joints_deg.size(), w.arm.chain.dof()));
  return w;
}

}  // namespace

WorldOptions load_world_options(const std::string& path) {
  return io::rethrow_as<WorldFileError>([&] { return read_world(path); });
}

}  // namespace dock6d::world::sim
