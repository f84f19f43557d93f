// calibration.yaml text and reading (see calibration_file.hpp).
#include "calibration/calibration_file.hpp"

#include <fmt/format.h>

#include "calibration/calibration_error.hpp"
#include "calibration/yaml_fields.hpp"

namespace dock6d::calibration {
namespace {

std::string matrix(const Pose& p) {
  const auto m = to_row_major(p);
  return yaml_numbers(m.data(), 16);
}

std::string intrinsics_yaml(const world::CameraIntrinsics& k) {
  std::vector<double> d = k.distortion;
  d.resize(5, 0.0);
  return fmt::format(
      "intrinsics:\n  width: {}\n  height: {}\n  fx: {:.17g}\n  fy: {:.17g}\n  cx: {:.17g}\n"
      "  cy: {:.17g}\n  distortion: {}\n",
      k.width_px, k.height_px, k.fx, k.fy, k.cx, k.cy, yaml_numbers(d.data(), 5));
}

std::string quoted(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}

std::string summary_yaml(const SolveSummary& s) {
  std::string o = fmt::format(
      "summary:\n  status: {}\n  usable: {}\n  message: {}\n  iterations: {}\n"
      "  initial_rms_px: {:.6g}\n  rms_px: {:.6g}\n  views: {}\n  corners: {}\n",
      s.status, s.usable ? "true" : "false", quoted(s.message), s.iterations, s.initial_rms_px,
      s.rms_px, s.views, s.corners);
  o += "  held:" + std::string(s.held.empty() ? " []\n" : "\n");
  for (const auto& h : s.held) o += "    - " + quoted(h) + "\n";
  o += "  skipped_images:" + std::string(s.skipped_images.empty() ? " []\n" : "\n");
  for (const auto& h : s.skipped_images) o += "    - " + quoted(h) + "\n";
  o += "parameters:\n";
  for (const auto& p : s.parameters)
    o += fmt::format("  - {{name: {}, value: {:.10g}, sigma: {:.4g}, unit: {}, held: {}}}\n",
                     quoted(p.name), p.value, p.sigma, quoted(p.unit), p.held ? "true" : "false");
  return o;
}

std::string header(const std::string& kind, double rms) {
  return fmt::format(
      "# dock6d calibration (format: calibration/README.md). Poses are row-major 4x4.\n"
      "kind: {}\nrms_px: {:.6g}\n",
      kind, rms);
}

}  // namespace

std::string calibration_yaml(const IntrinsicsResult& r) {
  return header("intrinsics", r.summary.rms_px) + intrinsics_yaml(r.intrinsics) +
         summary_yaml(r.summary);
}

std::string calibration_yaml(const HandEyeResult& r) {
  return header("hand-eye", r.summary.rms_px) + "ee_T_camera: " + matrix(r.ee_T_camera) +
         "\nbase_T_board: " + matrix(r.base_T_board) + "\n" + intrinsics_yaml(r.intrinsics) +
         summary_yaml(r.summary);
}

std::string calibration_yaml(const ChainCalibrationResult& r, const world::model::Chain& chain) {
  std::string o =
      header("chain", r.summary.rms_px) + "ee_T_camera: " + matrix(r.camera_in_end_dock) +
      "\nbase_T_board: " + matrix(r.base_T_board) + "\n" + intrinsics_yaml(r.intrinsics);
  o += fmt::format("chain:\n  name: {}\n  dof: {}\n  modules: {}\n", quoted(chain.name),
                   chain.dof(), chain.modules.size());
  o += "joint_names: [";
  for (std::size_t i = 0; i < r.joint_names.size(); ++i)
    o += (i ? ", " : "") + quoted(r.joint_names[i]);
  o += "]\njoint_offsets_rad: " +
       yaml_numbers(r.joint_offsets_rad.data(), int(r.joint_offsets_rad.size())) + "\n";
  o += "connections:" + std::string(r.connections.size() > 1 ? "\n" : " []\n");
  for (std::size_t m = 1; m < r.connections.size(); ++m)
    o += fmt::format("  - {{module: {}, matrix: {}}}\n", m, matrix(r.connections[m]));
  return o + summary_yaml(r.summary);
}

CalibrationFile read_calibration_file(const std::string& path, const world::model::Chain* chain) {
  Fields f = Fields::of_file(path, "calibration");
  CalibrationFile c;
  c.kind = f.text("kind");
  if (c.kind != "intrinsics" && c.kind != "hand-eye" && c.kind != "chain")
    fail_at(path, f.required("kind"),
            "kind '" + c.kind + "' is unknown, expected intrinsics, hand-eye or chain");
  c.rms_px = f.number("rms_px", 0);
  {
    Fields k(f.required("intrinsics"), path, "intrinsics");
    c.intrinsics.width_px = k.integer("width", 1, 100000);
    c.intrinsics.height_px = k.integer("height", 1, 100000);
    c.intrinsics.fx = k.number("fx", 1e-6);
    c.intrinsics.fy = k.number("fy", 1e-6);
    c.intrinsics.cx = k.number("cx");
    c.intrinsics.cy = k.number("cy");
    c.intrinsics.distortion = k.numbers("distortion", 5);
    k.finish();
  }
  auto pose = [&](const std::string& key) {
    const YAML::Node n = f.required(key);
    const auto p = from_row_major(number_list(n, path, key, 16));
    if (!p) fail_at(path, n, key + " is not a rigid transform, expected a row-major 4x4");
    return *p;
  };
  if (c.kind != "intrinsics") {
    c.ee_T_camera = pose("ee_T_camera");
    c.base_T_board = pose("base_T_board");
  }
  if (c.kind == "chain") {
    Fields ch(f.required("chain"), path, "chain");
    c.chain_name = ch.text("name");
    c.chain_dof = ch.integer("dof", 1);
    const int modules = ch.integer("modules", 1);
    ch.finish();
    if (chain && (c.chain_name != chain->name || c.chain_dof != chain->dof() ||
                  modules != static_cast<int>(chain->modules.size())))
      fail_at(path, f.required("chain"),
              fmt::format("written for chain '{}' with {} joints and {} modules, expected chain "
                          "'{}' with {} joints and {} modules",
                          c.chain_name, c.chain_dof, modules, chain->name, chain->dof(),
                          chain->modules.size()));
    f.required("joint_names");
    const auto off = f.numbers("joint_offsets_rad", c.chain_dof);
    c.joint_offsets_rad = Eigen::Map<const Eigen::VectorXd>(off.data(), c.chain_dof);
    const YAML::Node conns = f.sequence("connections", false);
    c.connections.assign(modules, Pose::Identity());
    if (static_cast<int>(conns.size()) != modules - 1)
      fail_at(path, conns,
              fmt::format("connections has {} entries, expected {} (modules - 1)", conns.size(),
                          modules - 1));
    for (std::size_t i = 0; i < conns.size(); ++i) {
      Fields e(conns[i], path, fmt::format("connections[{}]", i));
      const int m = e.integer("module", 1, modules - 1);
      const YAML::Node mn = e.required("matrix");
      const auto p = from_row_major(number_list(mn, path, "matrix", 16));
      if (!p) fail_at(path, mn, "matrix is not a rigid transform, expected a row-major 4x4");
      c.connections[m] = *p;
      e.finish();
    }
  }
  f.optional("summary");
  f.optional("parameters");
  f.finish();
  return c;
}

}  // namespace dock6d::calibration
