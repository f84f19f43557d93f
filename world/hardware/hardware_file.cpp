// The hardware file's reader, through the strict YAML reader
// (world/io/yaml_reader.hpp): one reader a section.
#include "world/hardware/hardware_file.hpp"

#include <filesystem>

#include "world/io/yaml_reader.hpp"
#include "world/model/chain_io.hpp"

namespace dock6d::world::hardware {
namespace {

using io::Count;
using io::MapReader;
using io::Range;

CameraIntrinsics read_camera(MapReader r) {
  CameraIntrinsics c;
  r.get("width_px", c.width_px, Range::in(1, 10000));
  r.get("height_px", c.height_px, Range::in(1, 10000));
  c.fx = r.number("fx", Range::positive());
  c.fy = c.fx;
  r.get("fy", c.fy, Range::positive());
  c.cx = 0.5 * (c.width_px - 1);
  c.cy = 0.5 * (c.height_px - 1);
  r.get("cx", c.cx, Range::in(0, c.width_px));
  r.get("cy", c.cy, Range::in(0, c.height_px));
  if (r.get("distortion", c.distortion, Count::between(0, 5)) && !c.distortion.empty() &&
      c.distortion.size() != 5)
    r.fail(r.node("distortion"), "'hardware.camera.distortion' has " +
                                     std::to_string(c.distortion.size()) +
                                     " entries (expected [k1, k2, p1, p2, k3] or [])");
  r.finish();
  return c;
}

RigInfo read_rig(MapReader r) {
  RigInfo g;
  r.get("pivot_point_m", g.pivot_point);
  if (r.get("pivot_axis", g.pivot_axis) && g.pivot_axis.norm() < 1e-9)
    r.fail(r.node("pivot_axis"), "'hardware.rig.pivot_axis' is zero (expected a direction)");
  g.pivot_axis.normalize();
  r.get("wheel_inertia_kg_m2", g.wheel_inertia_kg_m2, Range::in(0, 10));
  r.get("wheel_max_speed_rad_s", g.wheel_max_speed_rad_s, Range::in(0, 1000));
  r.finish();
  return g;
}

BusClientOptions read_bus(MapReader r) {
  BusClientOptions b;
  r.get("connect_timeout_s", b.connect_timeout_s, Range::in(0.01, 60));
  r.get("handshake_timeout_s", b.handshake_timeout_s, Range::in(0.01, 60));
  r.get("heartbeat_period_s", b.heartbeat_period_s, Range::in(0.005, 10));
  r.get("reconnect_period_s", b.reconnect_period_s, Range::in(0.01, 10));
  r.get("module_timeout_s", b.module_timeout_s, Range::in(0.01, 60));
  r.finish();
  return b;
}

ServoMapping read_servo(MapReader r) {
  ServoMapping m;
  m.id = static_cast<int>(r.integer("id", Range::in(0, 252)));
  if (r.get("direction", m.direction, Range::in(-1, 1)) && m.direction == 0)
    r.fail(r.node("direction"), "'" + r.key_name("direction") + "' is 0 (expected 1 or -1)");
  r.get_radians("zero_deg", m.zero_rad, Range::in(-360, 360));
  r.get("gear_ratio", m.gear_ratio, Range::in(1e-3, 1e3));
  r.finish();
  return m;
}

}  // namespace

HardwareSpec parse_hardware_file(const std::string& text, const std::string& label,
                                 const std::string& base_dir) {
  const YAML::Node root = io::parse_yaml(text, label);
  MapReader top(root, label, "", "the hardware file");
  MapReader h(top.required("hardware"), label, "hardware", "the hardware section");
  top.finish();
  HardwareSpec spec;
  spec.path = label;
  std::filesystem::path chain_path = h.text("chain", io::Text::kNonEmpty);
  if (chain_path.is_relative()) chain_path = std::filesystem::path(base_dir) / chain_path;
  spec.chain = model::load_chain(chain_path.string());
  spec.camera = read_camera(MapReader(h.required("camera"), label, "hardware.camera"));
  h.get("camera_timeout_s", spec.camera_timeout_s, Range::in(0.1, 120));
  if (h.has("rig")) spec.rig = read_rig(MapReader(h.node("rig"), label, "hardware.rig"));
  if (h.has("bus")) spec.bus = read_bus(MapReader(h.node("bus"), label, "hardware.bus"));
  if (h.has("servos")) {
    const YAML::Node servos = h.node("servos");
    if (!servos.IsSequence()) h.fail(servos, "'hardware.servos' must be a list of servos");
    for (std::size_t i = 0; i < servos.size(); ++i)
      spec.servos.push_back(
          read_servo(MapReader(servos[i], label, "hardware.servos[" + std::to_string(i) + "]")));
    if (static_cast<int>(spec.servos.size()) != spec.chain.dof())
      h.fail(servos, "'hardware.servos' lists " + std::to_string(spec.servos.size()) +
                         " joints, the chain has " + std::to_string(spec.chain.dof()) +
                         " (expected one servo a joint)");
  }
  if (h.has("safety")) {
    MapReader r(h.node("safety"), label, "hardware.safety", "the safety limits");
    for (const auto& kv : r.self()) {
      const std::string name = kv.first.Scalar();
      r.allow(name);
      const double value =
          io::read_number(kv.second, label, r.key_name(name), Range::non_negative());
      spec.safety.push_back(
          {name, value, label, kv.first.Mark().line + 1, kv.first.Mark().column + 1});
    }
    r.finish();
  }
  h.finish();
  return spec;
}

HardwareSpec load_hardware_file(const std::string& path) {
  const std::string text = io::read_text_file(path, "hardware file");
  const std::string dir = std::filesystem::path(path).parent_path().string();
  return parse_hardware_file(text, path, dir.empty() ? "." : dir);
}

}  // namespace dock6d::world::hardware
