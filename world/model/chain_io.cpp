// YAML loader for module and chain descriptions. Strict: unknown keys,
// missing keys, wrong types and inconsistent values are ModelErrors with the
// position of the offending node.
#include "world/model/chain_io.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <vector>

#include "world/io/yaml_reader.hpp"

namespace dock6d::world::model {
namespace {

using io::Count;
using io::MapReader;
using io::Range;

// Reads the module and chain descriptions of one file; every failure is an
// io::YamlError naming the node it is about.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const YAML::Node& node, const std::string& message) const {
    io::fail(file_, node, message);
  }

  // A mapping of `allowed` keys (checked first, so that a typo is named as
  // such), of which `required` must be present.
  MapReader map(const YAML::Node& n, const std::string& what,
                const std::vector<std::string>& allowed,
                const std::vector<std::string>& required) const {
    if (!n.IsMap())
      fail(n,
           fmt::format("{} must be a mapping (expected keys: {})", what, fmt::join(allowed, ", ")));
    MapReader r(n, file_, what);
    for (const auto& key : allowed) r.allow(key);
    r.finish();
    r.require(required);
    return r;
  }

  // {xyz_m: [x, y, z], rpy_deg: [roll, pitch, yaw]}, R = Rz(yaw) Ry(pitch) Rx(roll).
  Pose pose(const YAML::Node& n, const std::string& what) const {
    MapReader r = map(n, what, {"xyz_m", "rpy_deg"}, {});
    Pose p = Pose::Identity();
    Eigen::Vector3d xyz;
    if (r.get("xyz_m", xyz)) p.translation() = xyz;
    Eigen::Vector3d rpy;
    if (r.get_radians("rpy_deg", rpy)) {
      p.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                    Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                    Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                       .toRotationMatrix();
    }
    return p;
  }

  JointSpec joint(const YAML::Node& n, const std::string& what) const {
    const std::vector<std::string> keys = {
        "name", "kind", "origin", "axis", "limits_deg", "max_speed_rad_s", "max_torque_nm"};
    MapReader r = map(n, what, keys, keys);
    JointSpec j;
    j.name = r.text("name");
    j.kind = r.choice("kind", {"pitch", "roll"}) == "pitch" ? JointKind::kPitch : JointKind::kRoll;
    j.origin = pose(n["origin"], what + ".origin");
    const Eigen::Vector3d axis = r.vector3("axis");
    if (axis.norm() < 1e-9) fail(n["axis"], what + ".axis is zero (expected a non-zero vector)");
    j.axis = axis.normalized();
    const auto lim = r.numbers("limits_deg", Count::exactly(2));
    if (!(lim[0] < lim[1])) {
      fail(n["limits_deg"],
           fmt::format("{}.limits_deg is [{}, {}] (expected lower < upper)", what, lim[0], lim[1]));
    }
    j.lower_rad = lim[0] * io::kRadPerDeg;
    j.upper_rad = lim[1] * io::kRadPerDeg;
    j.max_speed_rad_s = r.number("max_speed_rad_s", Range::positive());
    j.max_torque_nm = r.number("max_torque_nm", Range::positive());
    return j;
  }

  LinkSpec link(const YAML::Node& n, const std::string& what) const {
    MapReader r =
        map(n, what, {"name", "box_size_m", "box_center", "mass_kg", "com_m", "inertia_kgm2"},
            {"name", "box_size_m", "mass_kg"});
    LinkSpec l;
    l.name = r.text("name");
    l.box_size_m = r.vector3("box_size_m");
    if ((l.box_size_m.array() < 0).any()) {
      fail(n["box_size_m"], what + ".box_size_m has a negative size (expected sizes >= 0)");
    }
    if (n["box_center"]) l.box_center = pose(n["box_center"], what + ".box_center");
    l.mass_kg = r.number("mass_kg", Range::non_negative());
    l.com = l.box_center.translation();
    r.get("com_m", l.com);
    std::vector<double> v;
    if (r.get("inertia_kgm2", v)) {
      if (v.size() != 3 && v.size() != 6)
        fail(n["inertia_kgm2"],
             fmt::format("'{}' has {} values (expected a list of 3 or 6 numbers: ixx iyy izz [ixy "
                         "ixz iyz])",
                         r.key_name("inertia_kgm2"), v.size()));
      l.inertia = Eigen::Vector3d(v[0], v[1], v[2]).asDiagonal();
      if (v.size() == 6) {
        l.inertia(0, 1) = l.inertia(1, 0) = v[3];
        l.inertia(0, 2) = l.inertia(2, 0) = v[4];
        l.inertia(1, 2) = l.inertia(2, 1) = v[5];
      }
      const Eigen::Vector3d ev =
          Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(l.inertia).eigenvalues();
      if (ev.minCoeff() < -1e-12 || ev(0) + ev(1) < ev(2) * (1 - 1e-9)) {
        fail(n["inertia_kgm2"], what +
                                    ".inertia_kgm2 is not a physical inertia (expected positive "
                                    "principal moments obeying the triangle inequality)");
      }
    } else {
      // A solid box of the link's mass, in the box's axes, about the com.
      const Eigen::Vector3d s = l.box_size_m.cwiseAbs2();
      const Eigen::Vector3d d(s.y() + s.z(), s.x() + s.z(), s.x() + s.y());
      const Eigen::Matrix3d rot = l.box_center.linear();
      l.inertia = rot * Eigen::Matrix3d((l.mass_kg / 12.0 * d).asDiagonal()) * rot.transpose();
    }
    return l;
  }

  ModuleSpec module(const YAML::Node& n, const std::string& what) const {
    const std::vector<std::string> keys = {"name", "joints", "links", "dock_b"};
    MapReader r = map(n, what, keys, keys);
    ModuleSpec m;
    m.name = r.text("name");
    const YAML::Node joints = n["joints"];
    if (!joints.IsSequence() || joints.size() == 0) {
      fail(joints, what + ".joints must be a non-empty list (expected one entry per joint)");
    }
    for (std::size_t i = 0; i < joints.size(); ++i) {
      m.joints.push_back(joint(joints[i], fmt::format("{}.joints[{}]", what, i)));
    }
    const YAML::Node links = n["links"];
    if (!links.IsSequence()) fail(links, what + ".links must be a list");
    if (links.size() != joints.size() + 1) {
      fail(links, fmt::format("{}.links has {} entries (expected {}: one more than joints)", what,
                              links.size(), joints.size() + 1));
    }
    for (std::size_t i = 0; i < links.size(); ++i) {
      m.links.push_back(link(links[i], fmt::format("{}.links[{}]", what, i)));
    }
    m.dock_b = pose(n["dock_b"], what + ".dock_b");
    std::string why;
    if (!m.is_valid(&why)) fail(n, why);
    return m;
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

// The reader's errors as ModelErrors (the type this loader documents).
template <class F>
auto as_model_error(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const ModelError&) {
    throw;
  } catch (const io::YamlError& e) {
    throw ModelError(e.file(), e.line(), e.column(), e.message());
  }
}

// Only regular files: a name like /dev/zero, a FIFO or /dev/stdin would
// otherwise be read forever (found while fuzzing: a hand-written input run
// through tests/fuzz/model_loader_fuzz hit its timeout).
bool is_regular(const std::filesystem::path& p) {
  std::error_code ec;
  return std::filesystem::is_regular_file(p, ec);
}

ModuleSpec read_module(const std::string& yaml_text, const std::string& file_label) {
  Reader r(file_label);
  const YAML::Node root = io::parse_yaml(yaml_text, file_label);
  if (!root.IsMap())
    r.fail(root, "a module file must be a mapping (expected top-level key 'module')");
  r.map(root, "the module file", {"module"}, {"module"});
  return r.module(root["module"], "module");
}

Chain read_chain(const std::string& yaml_text, const std::string& file_label,
                 const std::string& base_dir) {
  Reader r(file_label);
  const YAML::Node root = io::parse_yaml(yaml_text, file_label);
  if (!root.IsMap())
    r.fail(root, "a chain file must be a mapping (expected top-level key 'chain')");
  r.map(root, "the chain file", {"chain"}, {"chain"});
  const YAML::Node c = root["chain"];
  MapReader cr = r.map(c, "chain", {"name", "base_mount", "modules", "camera_in_end_dock"},
                       {"base_mount", "modules", "camera_in_end_dock"});
  Chain chain;
  cr.get("name", chain.name);
  chain.base_mount = r.pose(c["base_mount"], "chain.base_mount");
  chain.camera_in_end_dock = r.pose(c["camera_in_end_dock"], "chain.camera_in_end_dock");
  const YAML::Node mods = c["modules"];
  if (!mods.IsSequence() || mods.size() == 0) {
    r.fail(mods, "chain.modules must be a non-empty list (expected one entry per module)");
  }
  for (std::size_t i = 0; i < mods.size(); ++i) {
    const std::string what = fmt::format("chain.modules[{}]", i);
    const YAML::Node e = mods[i];
    MapReader er = r.map(e, what, {"module", "name", "connection", "turn_deg"}, {"module"});
    ModuleSpec m;
    const YAML::Node mn = e["module"];
    if (mn.IsScalar()) {
      std::filesystem::path p(mn.Scalar());
      if (p.is_relative()) p = std::filesystem::path(base_dir) / p;
      std::ifstream probe;
      if (is_regular(p)) probe.open(p);
      if (!probe.is_open()) {
        r.fail(mn, fmt::format("cannot open module file '{}' (expected a path relative to '{}')",
                               mn.Scalar(), base_dir));
      }
      m = load_module(p.string());
    } else if (mn.IsMap()) {
      m = r.module(mn, what + ".module");
    } else {
      r.fail(mn, what + ".module must be a file name or a module description");
    }
    er.get("name", m.name);
    Pose connection = mated_connection();
    if (e["connection"] && e["turn_deg"]) {
      r.fail(e["turn_deg"], what + " has both connection and turn_deg (expected one of them)");
    }
    if (i == 0 && (e["connection"] || e["turn_deg"])) {
      const YAML::Node bad = e["connection"] ? e["connection"] : e["turn_deg"];
      r.fail(bad, "the first module has no connection (expected base_mount to place it)");
    }
    if (e["connection"]) connection = r.pose(e["connection"], what + ".connection");
    double turn_rad = 0;
    if (er.get_radians("turn_deg", turn_rad)) connection = mated_connection(turn_rad);
    chain.append(m, connection);
  }
  return chain;
}

}  // namespace

ModuleSpec parse_module(const std::string& yaml_text, const std::string& file_label) {
  return as_model_error([&] { return read_module(yaml_text, file_label); });
}

Chain parse_chain(const std::string& yaml_text, const std::string& file_label,
                  const std::string& base_dir) {
  return as_model_error([&] { return read_chain(yaml_text, file_label, base_dir); });
}

ModuleSpec load_module(const std::string& path) {
  const std::string text = as_model_error([&] { return io::read_text_file(path, "module file"); });
  return parse_module(text, path);
}

Chain load_chain(const std::string& path) {
  const std::string dir = std::filesystem::path(path).parent_path().string();
  const std::string text = as_model_error([&] { return io::read_text_file(path, "chain file"); });
  return parse_chain(text, path, dir.empty() ? "." : dir);
}

std::string default_data_dir() {
  if (const char* env = std::getenv("DOCK6D_DATA_DIR"); env && *env) return env;
  // The source tree's world/data/ (CMake defines DOCK6D_SOURCE_DIR for this
  // file: __FILE__ may be relative under a compiler cache).
  return (std::filesystem::path(DOCK6D_SOURCE_DIR) / "world" / "data").string();
}

std::string default_data_path(const std::string& file_name) {
  return (std::filesystem::path(default_data_dir()) / file_name).string();
}

Chain load_default_arm(int modules) {
  if (modules < 1)
    throw std::invalid_argument(fmt::format("an arm needs >= 1 module, not {}", modules));
  Chain arm = load_chain(default_data_path("arm_2modules.yaml"));
  if (modules < 2) {
    arm.modules.resize(1);
    arm.connections.resize(1);
    arm.name = "arm_1module";
    return arm;
  }
  const ModuleSpec mod = load_module(default_data_path("superbot_module.yaml"));
  for (int i = 2; i < modules; ++i) arm.append(mod, mated_connection());
  if (modules > 2) arm.name = fmt::format("arm_{}modules", modules);
  return arm;
}

}  // namespace dock6d::world::model
