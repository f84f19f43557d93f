// The replay page generator: reads a run's files, exports the chain and the
// world's geometry, embeds them as JSON in the template of app/replay/web/
// (built into the binary: web_assets.hpp).
#include "app/replay/replay.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>
#include <optional>
#include <regex>
#include <sstream>

#include "app/batch.hpp"
#include "app/provenance.hpp"
#include "app/replay/web_assets.hpp"
#include "app/results.hpp"
#include "app/scenario.hpp"
#include "world/kinematics/chain_kinematics.hpp"
#include "world/sim/world_options.hpp"

namespace dock6d::tools {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using Pose = Eigen::Isometry3d;

Pose translation(const Eigen::Vector3d& t) {
  Pose p = Pose::Identity();
  p.translation() = t;
  return p;
}
Pose rotation(double angle_rad, const Eigen::Vector3d& axis) {
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(angle_rad, axis).toRotationMatrix();
  return p;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw ReplayError(p.string() + ": cannot read");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_text(const fs::path& p, const std::string& text) {
  const fs::path tmp = p.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw ReplayError(p.string() + ": cannot write");
    out << text;
  }
  fs::rename(tmp, p);
}

// A page file: from options.web_dir when it names one (to try a changed
// page without rebuilding), else the copy embedded at build time.
std::string web_file(const ReplayOptions& o, const std::string& name) {
  if (!o.web_dir.empty()) return read_text(fs::path(o.web_dir) / name);
  const auto text = web_asset(name);
  if (!text) throw ReplayError(name + ": not a page file this dock6d was built with");
  return std::string(*text);
}

// One CSV line split into fields (RFC 4180 quotes).
std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        out.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        out.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.emplace_back();
    } else if (c != '\r') {
      out.back() += c;
    }
  }
  return out;
}

// A CSV file: its header's column names and its rows (blank lines
// skipped). `kind` names the file in errors ("telemetry", "results"); a row
// with another number of fields than the header is an error at its line.
struct CsvFile {
  std::vector<std::string> names;
  std::vector<std::vector<std::string>> rows;
};

CsvFile read_csv(const fs::path& path, const std::string& kind) {
  std::ifstream in(path);
  if (!in) throw ReplayError(path.string() + ": cannot read " + kind);
  std::string line;
  if (!std::getline(in, line)) throw ReplayError(path.string() + ":1:1: empty " + kind + " file");
  CsvFile out{csv_fields(line), {}};
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    out.rows.push_back(csv_fields(line));
    if (out.rows.back().size() != out.names.size())
      throw ReplayError(path.string() + ":" + std::to_string(line_no) +
                        ":1: " + std::to_string(out.rows.back().size()) + " fields (expected " +
                        std::to_string(out.names.size()) + ")");
  }
  return out;
}

// telemetry.csv as {column name: [values]}; empty fields and "inf" are null
// (a joint the chain does not have yet, a blob out of view).
json telemetry_json(const fs::path& path) {
  const CsvFile csv = read_csv(path, "telemetry");
  const std::vector<std::string>& names = csv.names;
  std::vector<json> cols(names.size(), json::array());
  for (const std::vector<std::string>& f : csv.rows) {
    for (std::size_t i = 0; i < f.size(); ++i) {
      char* end = nullptr;
      const double v = std::strtod(f[i].c_str(), &end);
      if (f[i].empty() || end == f[i].c_str() || !std::isfinite(v))
        cols[i].push_back(nullptr);
      else
        cols[i].push_back(v);
    }
  }
  json out = json::object();
  for (std::size_t i = 0; i < names.size(); ++i) out[names[i]] = std::move(cols[i]);
  return out;
}

// trace.jsonl as {nodes: [path...], events: [[t, node index, status,
// reason code, halted, extra fields or null]...]}. Fields past t, node,
// status, reason and halted are passed through (a later executive may add
// counts).
json trace_json(const fs::path& path) {
  json nodes = json::array();
  json events = json::array();
  std::map<std::string, int> index;
  std::ifstream in(path);
  if (!in) return {{"nodes", nodes}, {"events", events}};
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    json e;
    try {
      e = json::parse(line);
    } catch (const json::exception& ex) {
      throw ReplayError(path.string() + ":" + std::to_string(line_no) +
                        ":1: not a JSON trace event: " + ex.what());
    }
    if (!e.is_object() || !e.contains("t") || !e["t"].is_number() || !e.contains("node") ||
        !e["node"].is_string() || !e.contains("status") || !e["status"].is_string())
      throw ReplayError(path.string() + ":" + std::to_string(line_no) +
                        ":1: a trace event needs t (number), node and status (strings)");
    const std::string node = e["node"].get<std::string>();
    auto [it, added] = index.emplace(node, static_cast<int>(nodes.size()));
    if (added) nodes.push_back(node);
    std::string reason;
    if (e.contains("reason") && e["reason"].is_object() && e["reason"].contains("code") &&
        e["reason"]["code"].is_string())
      reason = e["reason"]["code"].get<std::string>();
    const bool halted = e.value("halted", false);
    json extra = json::object();
    for (auto& [k, v] : e.items())
      if (k != "t" && k != "node" && k != "status" && k != "reason" && k != "halted") extra[k] = v;
    events.push_back(json::array(
        {e["t"], it->second, e["status"], reason, halted, extra.empty() ? json(nullptr) : extra}));
  }
  return {{"nodes", nodes}, {"events", events}};
}

// tree.txt (exec::render_ascii of the mission as run) as [{path, params}]
// in tree order: the nodes that never changed status too, which the trace
// does not name. A line that does not parse gives an empty list (the page
// then builds the tree from the trace's paths alone).
json tree_json(const fs::path& path) {
  std::ifstream in(path);
  json out = json::array();
  if (!in) return out;
  static const std::regex status_column(R"(\s{2,}(IDLE|RUNNING|SUCCESS|FAILURE)\b.*$)");
  std::vector<std::string> stack;  // labels of the current line's ancestors
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::size_t at = 0;
    std::size_t depth = 0;
    while (line.compare(at, 4, "|   ") == 0 || line.compare(at, 4, "    ") == 0) {
      at += 4;
      ++depth;
    }
    if (line.compare(at, 4, "|-- ") == 0 || line.compare(at, 4, "`-- ") == 0) {
      at += 4;
      ++depth;
    } else if (depth > 0) {
      return json::array();
    }
    if (depth > stack.size() || (depth == 0 && !stack.empty())) return json::array();
    std::string rest = std::regex_replace(line.substr(at), status_column, "");
    const std::size_t space = rest.find(' ');
    const std::string label = rest.substr(0, space);
    std::string params = space == std::string::npos ? "" : rest.substr(space + 1);
    while (!params.empty() && params.back() == ' ') params.pop_back();
    if (label.empty()) return json::array();
    stack.resize(depth);
    stack.push_back(label);
    std::string node;
    for (const auto& l : stack) node += "/" + l;
    out.push_back({{"path", node}, {"params", params}});
  }
  return out;
}

json matrix_json(const Eigen::Matrix3d& r) {
  json a = json::array();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) a.push_back(r(i, j));
  return a;
}
json vector_json(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }
// A pose as {r: row-major 3x3, p: [x, y, z]}.
json pose_json(const Pose& p) {
  return {{"r", matrix_json(p.linear())}, {"p", vector_json(p.translation())}};
}

// The chain the page draws: the arm grown by the target module (what
// aggregation makes of it: the module appended at the end dock, mated at
// 0 deg turn, the camera pinned to the arm's own end module). A run before
// aggregation uses the first `dof_initial` joints.
json chain_json(const world::sim::WorldOptions& w) {
  const world::model::Chain& initial = w.arm.chain;
  world::model::Chain grown = initial;
  grown.camera_module = grown.camera_module_index();
  grown.append(w.target_module.module, world::model::mated_connection(0.0));
  const world::kinematics::ChainKinematics kin(grown);
  json steps = json::array();
  for (const auto& s : kin.steps())
    steps.push_back({{"r", matrix_json(s.rot)}, {"p", vector_json(s.trans)}});
  json links = json::array();
  for (int m = 0; m < kin.module_count(); ++m) {
    const auto& mod = grown.modules[static_cast<std::size_t>(m)];
    for (std::size_t l = 0; l < mod.links.size(); ++l) {
      const auto ref = kin.link_ref(m, static_cast<int>(l));
      links.push_back({{"module", m},
                       {"joint", ref.joint},
                       {"box", pose_json(ref.offset * mod.links[l].box_center)},
                       {"size", vector_json(mod.links[l].box_size_m)}});
    }
  }
  const auto ref_json = [](const world::kinematics::FrameRef& f) {
    return json{{"joint", f.joint}, {"offset", pose_json(f.offset)}};
  };
  const int n0 = static_cast<int>(initial.modules.size());
  return {{"dof_initial", initial.dof()},
          {"modules_initial", n0},
          {"steps", steps},
          {"links", links},
          {"end_dock_initial", ref_json(kin.dock_b_ref(n0 - 1))},
          {"end_dock_grown", ref_json(kin.end_dock_ref())},
          {"camera", ref_json(kin.camera_ref())}};
}

// The target module at rest in its placement's frame (the bottom-face
// centre, z out of the support), as the sim builds it: dock B on the
// support, dock A facing up.
json target_json(const world::sim::WorldOptions& w, bool placed) {
  const auto& T = w.target;
  Pose place = Pose::Identity();
  json wedge = nullptr;
  constexpr double kDeg = M_PI / 180;
  if (T.on_wedge) {
    const double a = T.wedge_angle_deg * kDeg;
    const double L = T.wedge_footprint_m.x(), W = T.wedge_footprint_m.y();
    const double h = L * std::tan(a);
    const Pose wf =
        translation(T.position_m) * rotation(T.rpy_deg.z() * kDeg, Eigen::Vector3d::UnitZ());
    wedge = json::array();
    for (const Eigen::Vector3d& v :
         {Eigen::Vector3d(-L / 2, -W / 2, 0), Eigen::Vector3d(L / 2, -W / 2, 0),
          Eigen::Vector3d(L / 2, W / 2, 0), Eigen::Vector3d(-L / 2, W / 2, 0),
          Eigen::Vector3d(L / 2, -W / 2, h), Eigen::Vector3d(L / 2, W / 2, h)})
      wedge.push_back(vector_json(wf * v));
    place = wf * translation(Eigen::Vector3d(0, 0, h / 2)) * rotation(-a, Eigen::Vector3d::UnitY());
  } else {
    place = translation(T.position_m) * rotation(T.rpy_deg.z() * kDeg, Eigen::Vector3d::UnitZ()) *
            rotation(T.rpy_deg.y() * kDeg, Eigen::Vector3d::UnitY()) *
            rotation(T.rpy_deg.x() * kDeg, Eigen::Vector3d::UnitX());
  }
  // The module's own frames from a one-module chain based at dock A.
  world::model::Chain one;
  one.append(w.target_module.module);
  const world::kinematics::ChainKinematics kin(one);
  const Eigen::VectorXd q0 = Eigen::VectorXd::Zero(kin.dof());
  const Pose dock_b_in_a = kin.frame(q0, kin.dock_b_ref(0));
  const Pose dock_b_in_place = rotation(M_PI, Eigen::Vector3d::UnitX());  // faces the support
  const Pose dock_a_in_place = dock_b_in_place * dock_b_in_a.inverse();
  json boxes = json::array();
  const auto& mod = w.target_module.module;
  for (std::size_t l = 0; l < mod.links.size(); ++l) {
    const Pose link = kin.frame(q0, kin.link_ref(0, static_cast<int>(l)));
    boxes.push_back({{"box", pose_json(dock_a_in_place * link * mod.links[l].box_center)},
                     {"size", vector_json(mod.links[l].box_size_m)}});
  }
  return {{"placed", placed},
          {"place", pose_json(place)},
          {"dock_a_in_place", pose_json(dock_a_in_place)},
          {"boxes", boxes},
          {"wedge", wedge}};
}

json world_json(const world::sim::WorldOptions& w) {
  const auto pin = world::sim::pinhole(w.camera);
  return {{"bar_half_length_m", w.bar.half_length_m},
          {"pivot_height_m", w.pivot.height_m},
          {"bar_section_m", w.bar.section_m},
          {"table_size_m", json::array({w.table.size_m.x(), w.table.size_m.y()})},
          {"system_a_module_size_m", vector_json(w.system_a.module_size_m)},
          {"wheel_radius_m", w.system_a.wheel_radius_m},
          {"camera",
           {{"width_px", w.camera.width_px},
            {"height_px", w.camera.height_px},
            {"fx", pin.fx},
            {"fy", pin.fy},
            {"cx", pin.cx},
            {"cy", pin.cy},
            {"fps", w.camera.fps}}},
          {"source", w.source_file}};
}

// A pose as `dock6d` formats it (skills/skill_types.hpp format_pose:
// "[x y z] m, rpy [roll pitch yaw] deg", R = Rz(yaw) Ry(pitch) Rx(roll)),
// or nothing when `text` is not one.
std::optional<Pose> parse_pose(const std::string& text) {
  static const std::regex pose(R"(^\[(\S+) (\S+) (\S+)\] m, rpy \[(\S+) (\S+) (\S+)\] deg$)");
  std::smatch m;
  if (!std::regex_match(text, m, pose)) return std::nullopt;
  double v[6];
  for (int i = 0; i < 6; ++i) {
    char* end = nullptr;
    const std::string f = m[i + 1].str();
    v[i] = std::strtod(f.c_str(), &end);
    if (end != f.c_str() + f.size() || !std::isfinite(v[i])) return std::nullopt;
  }
  constexpr double kDeg = M_PI / 180;
  return translation({v[0], v[1], v[2]}) * rotation(v[5] * kDeg, Eigen::Vector3d::UnitZ()) *
         rotation(v[4] * kDeg, Eigen::Vector3d::UnitY()) *
         rotation(v[3] * kDeg, Eigen::Vector3d::UnitX());
}

// The target poses the skills located, in time order: every pose a node
// wrote when it succeeded (the trace's "outputs" of type pose: locate's
// `out`, in the arm-base frame).
std::vector<std::pair<double, Pose>> located_poses(const json& trace) {
  std::vector<std::pair<double, Pose>> out;
  for (const json& e : trace["events"]) {
    const json& extra = e[5];
    if (e[2] != "SUCCESS" || !extra.is_object() || !extra.contains("outputs") ||
        !extra["outputs"].is_object())
      continue;
    for (const auto& [name, o] : extra["outputs"].items()) {
      if (!o.is_object() || o.value("type", "") != "pose" || !o.contains("value") ||
          !o["value"].is_string())
        continue;
      if (const auto p = parse_pose(o["value"].get<std::string>()))
        out.emplace_back(e[0].get<double>(), *p);
    }
  }
  return out;
}

// Adds located_offset_{x,y,z}_mm to the telemetry columns: the last located
// target dock at or before each row, seen from the end dock at the row's
// joint angles (forward kinematics of the world's chain), in mm, beside
// telemetry's true dock_offset_*_mm. Null before the first locate, and once
// the arm has more joints than the chain (an aggregated module).
void add_located_offsets(json& telemetry, const json& trace, const world::model::Chain& chain) {
  const auto joint_column = [](int i) {  // appended, not summed: GCC 12's -Wrestrict false alarm
    std::string name = "q";
    name += std::to_string(i);
    name += "_rad";
    return name;
  };
  const auto located = located_poses(trace);
  const json& tel = telemetry;  // reads add no columns
  // The number in column `name` at `row`, or nothing.
  const auto number = [&](const std::string& name, std::size_t row) -> std::optional<double> {
    const auto it = tel.find(name);
    if (it == tel.end() || !it->is_array() || row >= it->size() || !(*it)[row].is_number())
      return std::nullopt;
    return (*it)[row].get<double>();
  };
  const auto t_col = tel.find("t_s");
  const std::size_t rows = t_col != tel.end() && t_col->is_array() ? t_col->size() : 0;
  const world::kinematics::ChainKinematics kin(chain);
  const int dof = kin.dof();
  json cols[3] = {json::array(), json::array(), json::array()};
  std::size_t next = 0;
  const Pose* target = nullptr;
  for (std::size_t row = 0; row < rows; ++row) {
    const std::optional<double> t = number("t_s", row);
    while (t && next < located.size() && located[next].first <= *t)
      target = &located[next++].second;
    Eigen::VectorXd q(dof);
    bool ok = target != nullptr && !number(joint_column(dof), row);  // not grown
    for (int i = 0; ok && i < dof; ++i) {
      const std::optional<double> qi = number(joint_column(i), row);
      ok = qi.has_value();
      if (ok) q[i] = *qi;
    }
    const Eigen::Vector3d d =
        ok ? Eigen::Vector3d((kin.end_dock(q).inverse() * *target).translation() * 1000)
           : Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) cols[k].push_back(ok ? json(d[k]) : json(nullptr));
  }
  telemetry["located_offset_x_mm"] = std::move(cols[0]);
  telemetry["located_offset_y_mm"] = std::move(cols[1]);
  telemetry["located_offset_z_mm"] = std::move(cols[2]);
}

// The world the run used, with its scenario's target placement when the
// scenario file names it (C-4's random rows resolved for the run's seed).
// Returns whether the placement was found.
bool load_world(const ReplayOptions& o, const json& summary, world::sim::WorldOptions* w) {
  const std::string world_file =
      o.world.empty() ? (fs::path(data_dir()) / "worlds" / "default.yaml").string() : o.world;
  try {
    *w = world::sim::load_world_options(world_file);
  } catch (const std::exception& e) {
    throw ReplayError(e.what());
  }
  const std::string scen_file =
      o.scenarios.empty()
          ? (fs::path(data_dir()) / "scenarios" / "table1.yaml").lexically_normal().string()
          : o.scenarios;
  const std::string name = summary.value("scenario", "");
  if (name.empty() || !fs::exists(scen_file)) return false;
  try {
    const ScenarioFile file = load_scenario_file(scen_file);
    const Scenario* s = file.find(name);
    if (!s) return false;
    const ResolvedScenario r = resolve_scenario(file, *s, summary.value("seed", s->seed));
    // As app/mission_run.cpp's apply_scenario places the target.
    w->target.position_m = r.target.position_m;
    w->target.rpy_deg = r.target.rpy_deg;
    w->target.on_wedge = r.on_wedge;
    if (r.on_wedge) w->target.wedge_angle_deg = r.wedge_angle_deg;
    if (r.on_wedge && r.wedge_footprint_m.x() > 0)
      w->target.wedge_footprint_m = r.wedge_footprint_m;
    return true;
  } catch (const std::exception& e) {
    throw ReplayError(e.what());
  }
}

// A JSON document safe inside <script>: no "</" closes the element early.
std::string script_json(const json& j) {
  std::string s = j.dump(-1, ' ', false, json::error_handler_t::replace);
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '<' && i + 1 < s.size() && s[i + 1] == '/') {
      out += "<\\/";
      ++i;
    } else {
      out += s[i];
    }
  }
  return out;
}

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

void replace_all(std::string& s, const std::string& key, const std::string& value) {
  for (std::size_t at = s.find(key); at != std::string::npos; at = s.find(key, at + value.size()))
    s.replace(at, key.size(), value);
}

// The page: the template with the shared head, its CSS and script inlined
// and the data embedded.
std::string render_page(const ReplayOptions& o, const std::string& html_file,
                        const std::string& js_file, const std::string& title,
                        const std::string& assets_rel, const json& data) {
  std::string page = web_file(o, html_file);
  replace_all(page, "{{HEAD}}", web_file(o, "head.html"));
  replace_all(page, "{{TITLE}}", html_escape(title));
  replace_all(page, "{{CSS}}", web_file(o, "replay.css"));
  replace_all(page, "{{ASSETS}}", assets_rel);
  // Data and code last: they may hold anything that looks like a key.
  const std::string js = web_file(o, js_file);
  const std::string data_text = script_json(data);
  const std::size_t d = page.find("{{DATA}}");
  if (d == std::string::npos) throw ReplayError(html_file + ": no {{DATA}}");
  page.replace(d, 8, data_text);
  const std::size_t s = page.find("{{SCRIPT}}", d + data_text.size());
  if (s == std::string::npos) throw ReplayError(html_file + ": no {{SCRIPT}}");
  page.replace(s, 10, js);
  return page;
}

// three.js (classic build) and its orbit controls beside the page.
void copy_three(const ReplayOptions& o, const fs::path& dest) {
  const fs::path root(o.three_dir);
  for (const fs::path& from :
       {root / "three.min.js", root / "examples" / "js" / "controls" / "OrbitControls.js"}) {
    if (!fs::exists(from))
      throw ReplayError(from.string() +
                        ": three.js is not installed (Debian's libjs-three; tools/bootstrap)");
    std::error_code ec;
    fs::copy_file(from, dest / from.filename(), fs::copy_options::update_existing, ec);
    if (ec) throw ReplayError((dest / from.filename()).string() + ": " + ec.message());
  }
}

// The run's video.mp4 (world/sim/video_recorder: the outside view and the
// arm camera side by side) is MPEG-4 part 2 (OpenCV's mp4v), which browsers
// do not play: the page gets the camera half as VP8, camera.webm, made once
// (again only when video.mp4 is newer). Returns the copy's file name, or ""
// when there is no video or it cannot be converted (then *why says why).
std::string browser_video(const fs::path& dir, std::string* why) {
  const fs::path src = dir / "video.mp4", dst = dir / "camera.webm";
  if (!fs::exists(src)) return "";
  std::error_code ec;
  if (fs::exists(dst) && fs::last_write_time(dst, ec) >= fs::last_write_time(src, ec))
    return dst.filename().string();
  cv::VideoCapture in(src.string());
  if (!in.isOpened()) {
    *why = src.string() + ": cannot read";
    return "";
  }
  const double fps = in.get(cv::CAP_PROP_FPS) > 0 ? in.get(cv::CAP_PROP_FPS) : 15;
  const int w = static_cast<int>(in.get(cv::CAP_PROP_FRAME_WIDTH));
  const int h = static_cast<int>(in.get(cv::CAP_PROP_FRAME_HEIGHT));
  // Two views side by side: the camera is the right one.
  const cv::Rect camera = w >= 2 * h ? cv::Rect(w / 2, 0, w - w / 2, h) : cv::Rect(0, 0, w, h);
  const fs::path tmp = dir / "camera.tmp.webm";
  cv::VideoWriter out;
  {
    // FFmpeg's muxer warns that 'VP80' is not WebM's tag, and writes VP8 anyway.
    const int saved = ::dup(2);
    const int null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) ::dup2(null, 2);
    out.open(tmp.string(), cv::VideoWriter::fourcc('V', 'P', '8', '0'), fps, camera.size(), true);
    if (saved >= 0) ::dup2(saved, 2);
    if (null >= 0) ::close(null);
    if (saved >= 0) ::close(saved);
  }
  if (!out.isOpened()) {
    *why = "this OpenCV cannot write VP8 (WebM), so the browser cannot show video.mp4";
    return "";
  }
  cv::Mat frame;
  while (in.read(frame)) out.write(frame(camera));
  out.release();
  fs::rename(tmp, dst, ec);
  if (ec) {
    *why = dst.string() + ": " + ec.message();
    return "";
  }
  return dst.filename().string();
}

json read_json_file(const fs::path& p) {
  if (!fs::exists(p)) return json::object();
  try {
    return json::parse(read_text(p));
  } catch (const json::exception& e) {
    throw ReplayError(p.string() + ": malformed JSON: " + e.what());
  }
}

}  // namespace

bool is_run_dir(const std::string& dir) {
  return fs::exists(fs::path(dir) / "summary.json") || fs::exists(fs::path(dir) / "telemetry.csv");
}

bool is_batch_dir(const std::string& dir) { return fs::exists(fs::path(dir) / "results.csv"); }

std::string write_run_replay(const std::string& run_dir, const ReplayOptions& options,
                             const std::string& assets_rel) {
  const fs::path dir(run_dir);
  if (!fs::is_directory(dir)) throw ReplayError(run_dir + ": not a folder");
  if (!fs::exists(dir / "telemetry.csv"))
    throw ReplayError((dir / "telemetry.csv").string() +
                      ": no telemetry (run with dock6d run --out DIR)");
  const json summary = read_json_file(dir / "summary.json");
  world::sim::WorldOptions w;
  const bool placed = load_world(options, summary, &w);
  json data = {{"summary", summary},
               {"world", world_json(w)},
               {"chain", chain_json(w)},
               {"target", target_json(w, placed)},
               {"telemetry", telemetry_json(dir / "telemetry.csv")},
               {"trace", trace_json(dir / "trace.jsonl")},
               {"tree", tree_json(dir / "tree.txt")},
               {"video", nullptr},
               {"video_note", ""}};
  add_located_offsets(data["telemetry"], data["trace"], w.arm.chain);
  std::string why;
  const std::string video = browser_video(dir, &why);
  if (!video.empty()) data["video"] = video;
  data["video_note"] = why;
  const std::string title = "dock6d replay: " + summary.value("scenario", dir.filename().string()) +
                            " seed " + std::to_string(summary.value("seed", 0ull));
  if (assets_rel.empty()) copy_three(options, dir);
  const std::string page = render_page(options, "replay.html", "replay.js", title,
                                       assets_rel.empty() ? "" : assets_rel + "/", data);
  const fs::path out = dir / "replay.html";
  write_text(out, page);
  return out.string();
}

std::string write_batch_index(const std::string& batch_dir, const ReplayOptions& options) {
  const fs::path dir(batch_dir);
  const fs::path csv = dir / "results.csv";
  const CsvFile results = read_csv(csv, "results");
  const std::vector<std::string>& names = results.names;
  const auto col = [&](const std::string& n) {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == n) return static_cast<int>(i);
    throw ReplayError(csv.string() + ":1:1: no column " + n);
  };
  const int c_scen = col("scenario"), c_cat = col("category"), c_seed = col("seed"),
            c_status = col("status"), c_reason = col("failure_reason"), c_sim = col("sim_time_s"),
            c_err = col("dock_error_mm");
  int c_setting = -1, c_ttd = -1;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == "setting") c_setting = static_cast<int>(i);
    if (names[i] == "time_to_dock_s") c_ttd = static_cast<int>(i);
  }
  copy_three(options, dir);
  std::vector<RunSummary> runs;
  json run_list = json::array();
  for (const std::vector<std::string>& f : results.rows) {
    RunSummary s;
    s.scenario = f[static_cast<std::size_t>(c_scen)];
    s.category = f[static_cast<std::size_t>(c_cat)];
    if (c_setting >= 0) s.setting = f[static_cast<std::size_t>(c_setting)];
    s.seed = std::strtoull(f[static_cast<std::size_t>(c_seed)].c_str(), nullptr, 10);
    s.status = f[static_cast<std::size_t>(c_status)];
    s.failure_reason = f[static_cast<std::size_t>(c_reason)];
    s.sim_time_s = std::strtod(f[static_cast<std::size_t>(c_sim)].c_str(), nullptr);
    s.dock_error_mm = std::strtod(f[static_cast<std::size_t>(c_err)].c_str(), nullptr);
    if (c_ttd >= 0)
      s.time_to_dock_s = std::strtod(f[static_cast<std::size_t>(c_ttd)].c_str(), nullptr);
    runs.push_back(s);
    const std::string rel = "runs/" + run_dir_name(s.scenario, s.seed);
    std::string page;
    if (is_run_dir((dir / rel).string()) && fs::exists(dir / rel / "telemetry.csv")) {
      write_run_replay((dir / rel).string(), options, "../..");
      page = rel + "/replay.html";
    }
    run_list.push_back({{"scenario", s.scenario},
                        {"category", s.category},
                        {"seed", s.seed},
                        {"status", s.status},
                        {"failure_reason", s.failure_reason},
                        {"sim_time_s", s.sim_time_s},
                        {"dock_error_mm", s.dock_error_mm},
                        {"page", page}});
  }
  json rows = json::array();
  for (const TableRow& r : table_rows(runs)) {
    json failures = json::array();
    for (const auto& [reason, n] : r.failures) failures.push_back(json::array({reason, n}));
    rows.push_back({{"category", r.category},
                    {"setting", r.setting},
                    {"runs", r.runs},
                    {"successes", r.successes},
                    {"mean_time_to_dock_s", r.mean_time_to_dock_s},
                    {"failures", failures}});
  }
  const json data = {{"folder", fs::absolute(dir).lexically_normal().string()},
                     {"rows", rows},
                     {"runs", run_list}};
  const std::string page = render_page(
      options, "batch.html", "batch.js",
      "dock6d batch: " + fs::absolute(dir).lexically_normal().filename().string(), "", data);
  const fs::path out = dir / "index.html";
  write_text(out, page);
  return out.string();
}

std::string write_replay(const std::string& dir, const ReplayOptions& options) {
  if (is_batch_dir(dir)) return write_batch_index(dir, options);
  if (is_run_dir(dir)) return write_run_replay(dir, options);
  throw ReplayError(dir +
                    ": neither a run (summary.json, telemetry.csv) nor a batch (results.csv)");
}

namespace {

std::atomic<bool> g_stop{false};
void on_stop(int) { g_stop.store(true); }

std::string content_type(const fs::path& p) {
  const std::string e = p.extension().string();
  if (e == ".html") return "text/html; charset=utf-8";
  if (e == ".js") return "text/javascript";
  if (e == ".css") return "text/css";
  if (e == ".json") return "application/json";
  if (e == ".mp4") return "video/mp4";
  if (e == ".webm") return "video/webm";
  if (e == ".png") return "image/png";
  if (e == ".csv" || e == ".md" || e == ".txt" || e == ".jsonl") return "text/plain; charset=utf-8";
  return "application/octet-stream";
}

void respond(int fd, const fs::path& root, const std::string& request) {
  std::istringstream rq(request);
  std::string method, target;
  rq >> method >> target;
  std::string path = target.substr(0, target.find_first_of("?#"));
  std::string decoded;
  for (std::size_t i = 0; i < path.size(); ++i) {
    if (path[i] == '%' && i + 2 < path.size()) {
      decoded += static_cast<char>(std::stoi(path.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      decoded += path[i];
    }
  }
  std::string status = "200 OK", body, type = "text/plain", range_header;
  const fs::path file = (root / fs::path(decoded).relative_path()).lexically_normal();
  const std::string rel = file.lexically_relative(root).string();
  if (method != "GET") {
    status = "405 Method Not Allowed";
  } else if (rel.empty() || rel.rfind("..", 0) == 0 || !fs::is_regular_file(file)) {
    status = "404 Not Found";
    body = "not found\n";
  } else {
    body = read_text(file);
    type = content_type(file);
    // A byte range (the browser seeks in the video with these).
    const std::string key = "\r\nRange: bytes=";
    const std::size_t r = request.find(key);
    if (r != std::string::npos && !body.empty()) {
      const std::size_t at = r + key.size();
      const std::size_t from = std::strtoull(request.c_str() + at, nullptr, 10);
      const std::size_t dash = request.find('-', at);
      std::size_t to = body.size() - 1;
      if (dash != std::string::npos && std::isdigit(static_cast<unsigned char>(request[dash + 1])))
        to = std::min<std::size_t>(to, std::strtoull(request.c_str() + dash + 1, nullptr, 10));
      if (from <= to && from < body.size()) {
        range_header = "\r\nContent-Range: bytes " + std::to_string(from) + "-" +
                       std::to_string(to) + "/" + std::to_string(body.size());
        body = body.substr(from, to - from + 1);
        status = "206 Partial Content";
      }
    }
  }
  const std::string head = "HTTP/1.1 " + status + "\r\nContent-Type: " + type +
                           "\r\nAccept-Ranges: bytes" + range_header +
                           "\r\nContent-Length: " + std::to_string(body.size()) +
                           "\r\nConnection: close\r\n\r\n";
  const std::string all = head + body;
  for (std::size_t sent = 0; sent < all.size();) {
    const ssize_t n = ::send(fd, all.data() + sent, all.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;
    sent += static_cast<std::size_t>(n);
  }
}

}  // namespace

int serve_folder(const std::string& root_dir, int port, const std::string& page) {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  if (s < 0) return 2;
  const int yes = 1;
  ::setsockopt(s, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(s, 16) != 0) {
    std::cerr << "dock6d view: cannot listen on 127.0.0.1:" << port << "\n";
    ::close(s);
    return 2;
  }
  const fs::path root = fs::absolute(root_dir).lexically_normal();
  std::cout << "http://127.0.0.1:" << port << "/" << page << std::endl;
  g_stop.store(false);
  std::signal(SIGINT, on_stop);
  std::signal(SIGTERM, on_stop);
  while (!g_stop.load()) {
    pollfd p{s, POLLIN, 0};
    if (::poll(&p, 1, 200) <= 0) continue;
    const int c = ::accept(s, nullptr, nullptr);
    if (c < 0) continue;
    std::string request;
    char buf[4096];
    while (request.find("\r\n\r\n") == std::string::npos && request.size() < 65536) {
      pollfd pc{c, POLLIN, 0};
      if (::poll(&pc, 1, 2000) <= 0) break;
      const ssize_t n = ::recv(c, buf, sizeof buf, 0);
      if (n <= 0) break;
      request.append(buf, static_cast<std::size_t>(n));
    }
    try {
      respond(c, root, request);
    } catch (const std::exception&) {
    }
    ::close(c);
  }
  ::close(s);
  return 0;
}

}  // namespace dock6d::tools
