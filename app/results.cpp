// Writers and readers of the run and batch result files; see results.hpp.
#include "app/results.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <sstream>
#include <stdexcept>
#include <variant>

namespace dock6d::tools {
namespace {

std::string number(double v, int decimals) {
  if (!std::isfinite(v)) return "";
  return fmt::format("{:.{}f}", v, decimals);
}

// The median (mean of the middle two for an even count) and the maximum;
// -1 for none.
void median_and_max(std::vector<double> v, double& median, double& max) {
  if (v.empty()) return;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  max = v.back();
}

std::string error_cell(double median, double max, int decimals) {
  if (median < 0) return "-";
  return number(median, decimals) + " / " + number(max, decimals);
}

// The provenance lines of summary.md: each field's value in the first run,
// and "varies" with the distinct values when the runs differ.
std::string provenance_markdown(const std::vector<RunSummary>& runs) {
  if (runs.empty()) return "";
  using Field = std::pair<const char*, std::function<std::string(const RunSummary&)>>;
  const auto terms = [](const RunSummary& r) {
    std::string t = r.noise;
    std::string list;
    for (const auto& [k, v] : r.noise_terms)
      if (v != 0) list += (list.empty() ? "" : ", ") + fmt::format("{} {}", k, v);
    return t + (list.empty() ? "" : " (" + list + ")");
  };
  const std::vector<Field> fields = {
      {"Mission", [](const RunSummary& r) { return r.mission_file; }},
      {"Tree hash", [](const RunSummary& r) { return r.tree_hash; }},
      {"World", [](const RunSummary& r) { return r.world_file; }},
      {"Scenarios", [](const RunSummary& r) { return r.scenario_file; }},
      {"Noise", terms},
      {"Faults",
       [](const RunSummary& r) { return r.faults_file.empty() ? "none" : r.faults_file; }},
      {"Calibration",
       [](const RunSummary& r) {
         return r.calibration_file.empty() ? "none (nominal camera and chain)" : r.calibration_file;
       }},
      {"dock6d", [](const RunSummary& r) {
         return r.dock6d_version + ", commit " + r.git_commit + ", " + r.build_type + " build";
       }}};
  std::string o;
  for (const auto& [label, get] : fields) {
    std::vector<std::string> values;
    for (const auto& r : runs) {
      if (r.status == "error" && r.tree_hash.empty()) continue;  // never got that far
      const std::string v = get(r);
      if (std::find(values.begin(), values.end(), v) == values.end()) values.push_back(v);
    }
    std::string text;
    for (const auto& v : values) text += (text.empty() ? "" : "; ") + ("`" + v + "`");
    if (values.size() > 1) text = "varies: " + text;
    o += fmt::format("- {}: {}\n", label, values.empty() ? "-" : text);
  }
  // Seeds per row: the first and last (runs of a row draw consecutive seeds).
  std::string seeds;
  std::map<std::string, std::pair<std::uint64_t, std::uint64_t>> range;
  std::vector<std::string> order;
  for (const auto& r : runs) {
    auto [it, fresh] = range.try_emplace(r.scenario, r.seed, r.seed);
    if (fresh) order.push_back(r.scenario);
    it->second.first = std::min(it->second.first, r.seed);
    it->second.second = std::max(it->second.second, r.seed);
  }
  for (const auto& name : order)
    seeds += (seeds.empty() ? "" : ", ") +
             fmt::format("{} {}..{}", name, range[name].first, range[name].second);
  o += "- Seeds: " + seeds + "\n";
  return o;
}

}  // namespace

namespace {

// summary.json as one list of keys and the members they hold, in the file's
// order: summary_to_json writes it and summary_from_json reads it back.
template <class S>
using Member =
    std::variant<std::string S::*, double S::*, bool S::*, int S::*, std::uint64_t S::*,
                 std::optional<std::uint64_t> S::*, std::vector<std::string> S::*,
                 std::vector<double> S::*, std::vector<std::pair<std::string, double>> S::*,
                 std::optional<CalibrationError> S::*>;
template <class S>
struct Field {
  const char* key;
  Member<S> member;
};

const Field<CalibrationError> kCalibrationErrorFields[] = {
    {"given", &CalibrationError::given},
    {"camera_mount_deg", &CalibrationError::camera_mount_deg},
    {"camera_mount_mm", &CalibrationError::camera_mount_mm},
    {"joint_offset_max_deg", &CalibrationError::joint_offset_max_deg},
    {"joint_offset_deg", &CalibrationError::joint_offset_deg},
    {"connection_max_mm", &CalibrationError::connection_max_mm},
    {"connection_max_deg", &CalibrationError::connection_max_deg},
    {"fx_px", &CalibrationError::fx_px},
    {"fy_px", &CalibrationError::fy_px},
    {"cx_px", &CalibrationError::cx_px},
    {"cy_px", &CalibrationError::cy_px},
    {"k1", &CalibrationError::k1},
    {"intrinsics_max_px", &CalibrationError::intrinsics_max_px},
};

const Field<RunSummary> kSummaryFields[] = {
    {"mission", &RunSummary::mission},
    {"scenario", &RunSummary::scenario},
    {"category", &RunSummary::category},
    {"setting", &RunSummary::setting},
    {"seed", &RunSummary::seed},
    {"build_seed", &RunSummary::build_seed},
    {"status", &RunSummary::status},
    {"failure_reason", &RunSummary::failure_reason},
    {"failure_message", &RunSummary::failure_message},
    {"sim_time_s", &RunSummary::sim_time_s},
    {"wall_time_s", &RunSummary::wall_time_s},
    {"docked", &RunSummary::docked},
    {"lifted", &RunSummary::lifted},
    {"dock_error_mm", &RunSummary::dock_error_mm},
    {"dock_error_deg", &RunSummary::dock_error_deg},
    {"time_to_dock_s", &RunSummary::time_to_dock_s},
    {"modules_aggregated", &RunSummary::modules_aggregated},
    {"final_dof", &RunSummary::final_dof},
    {"phase_times_s", &RunSummary::phase_times_s},
    {"drawn_from", &RunSummary::drawn_from},
    {"interrupted", &RunSummary::interrupted},
    {"unsafe", &RunSummary::unsafe},
    {"unsafe_reasons", &RunSummary::unsafe_reasons},
    {"mission_file", &RunSummary::mission_file},
    {"tree_hash", &RunSummary::tree_hash},
    {"world_file", &RunSummary::world_file},
    {"scenario_file", &RunSummary::scenario_file},
    {"noise", &RunSummary::noise},
    {"noise_terms", &RunSummary::noise_terms},
    {"faults_file", &RunSummary::faults_file},
    {"calibration_file", &RunSummary::calibration_file},
    {"calibration_error", &RunSummary::calibration_error},
    {"dock6d_version", &RunSummary::dock6d_version},
    {"git_commit", &RunSummary::git_commit},
    {"build_type", &RunSummary::build_type},
    {"video_codec", &RunSummary::video_codec},
};

template <class S>
nlohmann::ordered_json fields_to_json(const S& s, std::span<const Field<S>> fields);
template <class S>
void fields_from_json(const nlohmann::json& j, std::span<const Field<S>> fields, S* s);

// One value written: optional ones only when set.
template <class T>
void put(nlohmann::ordered_json& j, const char* key, const T& v) {
  j[key] = v;
}
void put(nlohmann::ordered_json& j, const char* key, const std::optional<std::uint64_t>& v) {
  if (v) j[key] = *v;
}
void put(nlohmann::ordered_json& j, const char* key,
         const std::vector<std::pair<std::string, double>>& terms) {
  nlohmann::ordered_json o = nlohmann::ordered_json::object();
  for (const auto& [k, v] : terms) o[k] = v;
  j[key] = o;
}
void put(nlohmann::ordered_json& j, const char* key, const std::optional<CalibrationError>& e) {
  if (e)
    j[key] = fields_to_json(*e, std::span<const Field<CalibrationError>>(kCalibrationErrorFields));
}

// One value read: one of the wrong type is skipped (the member keeps its
// default), as are the wrong-typed elements of an array or object.
bool holds(const nlohmann::json& v, const std::string*) { return v.is_string(); }
bool holds(const nlohmann::json& v, const double*) { return v.is_number(); }
bool holds(const nlohmann::json& v, const bool*) { return v.is_boolean(); }
bool holds(const nlohmann::json& v, const int*) { return v.is_number_integer(); }
bool holds(const nlohmann::json& v, const std::uint64_t*) { return v.is_number_unsigned(); }
template <class T>
void take(const nlohmann::json& v, T* out) {
  if (holds(v, out)) *out = v.get<T>();
}
void take(const nlohmann::json& v, std::optional<std::uint64_t>* out) {
  if (v.is_number_unsigned()) *out = v.get<std::uint64_t>();
}
template <class T>
void take(const nlohmann::json& v, std::vector<T>* out) {
  if (!v.is_array()) return;
  for (const auto& e : v)
    if (holds(e, static_cast<const T*>(nullptr))) out->push_back(e.get<T>());
}
void take(const nlohmann::json& v, std::vector<std::pair<std::string, double>>* out) {
  if (!v.is_object()) return;
  for (const auto& [k, e] : v.items())
    if (e.is_number()) out->emplace_back(k, e.get<double>());
}
void take(const nlohmann::json& v, std::optional<CalibrationError>* out) {
  if (!v.is_object()) return;
  CalibrationError e;
  fields_from_json(v, std::span<const Field<CalibrationError>>(kCalibrationErrorFields), &e);
  *out = e;
}

template <class S>
nlohmann::ordered_json fields_to_json(const S& s, std::span<const Field<S>> fields) {
  nlohmann::ordered_json j;
  for (const Field<S>& f : fields)
    std::visit([&](auto member) { put(j, f.key, s.*member); }, f.member);
  return j;
}

template <class S>
void fields_from_json(const nlohmann::json& j, std::span<const Field<S>> fields, S* s) {
  for (const Field<S>& f : fields) {
    const auto it = j.find(f.key);
    if (it != j.end()) std::visit([&](auto member) { take(*it, &(s->*member)); }, f.member);
  }
}

nlohmann::ordered_json summary_to_json(const RunSummary& s) {
  return fields_to_json(s, std::span<const Field<RunSummary>>(kSummaryFields));
}

// Unknown keys are ignored and missing ones keep RunSummary's defaults, so
// an older file still reads.
RunSummary summary_from_json(const nlohmann::json& j) {
  RunSummary s;
  fields_from_json(j, std::span<const Field<RunSummary>>(kSummaryFields), &s);
  return s;
}

}  // namespace

void write_summary_json(const std::string& path, const RunSummary& s) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw std::runtime_error("cannot write " + tmp);
    out << summary_to_json(s).dump(2) << "\n";
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw std::runtime_error("cannot write " + path);
}

RunSummary read_summary_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": no summary.json");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path + ": malformed summary.json: " + e.what());
  }
  if (!j.is_object()) throw std::runtime_error(path + ": malformed summary.json: not an object");
  return summary_from_json(j);
}

std::string summary_json_line(const RunSummary& s) { return summary_to_json(s).dump(); }

RunSummary summary_from_json_line(const std::string& line) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(line);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(std::string("malformed run summary: ") + e.what());
  }
  if (!j.is_object()) throw std::runtime_error("malformed run summary: not a JSON object");
  return summary_from_json(j);
}

bool TelemetryWriter::open(const std::string& path, int max_dof) {
  out_.open(path);
  if (!out_) return false;
  max_dof_ = max_dof;
  out_ << "t_s,rig_angle_rad,wheel_speed_rad_s";
  for (int i = 0; i < max_dof_; ++i) out_ << ",q" << i << "_rad";
  out_ << ",blob_error_px,dock_offset_x_mm,dock_offset_y_mm,dock_offset_z_mm\n";
  return true;
}

void TelemetryWriter::row(double t_s, double rig_angle_rad, double wheel_speed_rad_s,
                          const Eigen::VectorXd& joints_rad, double blob_error_px,
                          const Eigen::Vector3d& dock_offset_m) {
  if (!out_) return;
  out_ << number(t_s, 4) << ',' << number(rig_angle_rad, 6) << ',' << number(wheel_speed_rad_s, 4);
  for (int i = 0; i < max_dof_; ++i) {
    out_ << ',';
    if (i < joints_rad.size()) out_ << number(joints_rad[i], 5);
  }
  // An infinite blob error (nothing seen) is written as "inf".
  out_ << ',' << (std::isinf(blob_error_px) ? std::string("inf") : number(blob_error_px, 2));
  for (int i = 0; i < 3; ++i) out_ << ',' << number(dock_offset_m[i] * 1000, 2);
  out_ << '\n';
  out_.flush();  // a killed run leaves its telemetry complete to then
}

void TelemetryWriter::close() {
  if (out_.is_open()) out_.close();
}

const std::vector<std::string>& run_output_files() {
  static const std::vector<std::string> files = {"summary.json",  "summary.json.tmp", "trace.jsonl",
                                                 "telemetry.csv", "counts.jsonl",     "tree.txt",
                                                 "video.mp4"};
  return files;
}

void clear_run_outputs(const std::string& dir) {
  for (const auto& f : run_output_files()) {
    std::error_code ec;
    std::filesystem::remove(std::filesystem::path(dir) / f, ec);
  }
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + "\"";
}

const std::vector<std::string>& results_csv_columns() {
  static const std::vector<std::string> cols = {
      "scenario", "category", "seed", "status", "failure_reason", "sim_time_s", "wall_time_s",
      "docked", "lifted", "dock_error_mm", "dock_error_deg", "setting", "time_to_dock_s",
      "drawn_from",
      // How the run was made (docs/outputs.md).
      "mission_file", "tree_hash", "world_file", "scenario_file", "noise", "faults_file",
      "calibration_file", "dock6d_version", "git_commit", "build_type",
      // The evaluator's unsafe verdict; its reasons joined by "; ".
      "unsafe", "unsafe_reasons"};
  return cols;
}

std::string results_csv_header() {
  std::string h;
  for (const auto& c : results_csv_columns()) h += (h.empty() ? "" : ",") + c;
  return h;
}

std::string results_csv_row(const RunSummary& s) {
  std::ostringstream o;
  o << csv_field(s.scenario) << ',' << csv_field(s.category) << ',' << s.seed << ',' << s.status
    << ',' << csv_field(s.failure_reason) << ',' << number(s.sim_time_s, 3) << ','
    << number(s.wall_time_s, 3) << ',' << (s.docked ? "true" : "false") << ','
    << (s.lifted ? "true" : "false") << ',' << number(s.dock_error_mm, 3) << ','
    << number(s.dock_error_deg, 3) << ',' << csv_field(s.setting) << ','
    << number(s.time_to_dock_s, 3) << ',' << csv_field(s.drawn_from);
  for (const std::string* f :
       {&s.mission_file, &s.tree_hash, &s.world_file, &s.scenario_file, &s.noise, &s.faults_file,
        &s.calibration_file, &s.dock6d_version, &s.git_commit, &s.build_type})
    o << ',' << csv_field(*f);
  std::string reasons;
  for (const auto& r : s.unsafe_reasons) reasons += (reasons.empty() ? "" : "; ") + r;
  o << ',' << (s.unsafe ? "true" : "false") << ',' << csv_field(reasons);
  return o.str();
}

void write_results_csv(const std::string& path, const std::vector<RunSummary>& runs) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path);
  out << results_csv_header() << '\n';
  for (const auto& r : runs) out << results_csv_row(r) << '\n';
}

std::vector<TableRow> table_rows(const std::vector<RunSummary>& runs) {
  std::vector<std::string> order;
  std::map<std::string, TableRow> rows;
  std::map<std::string, std::map<std::string, int>> failures;
  std::map<std::string, std::pair<double, int>> dock_times;
  std::map<std::string, std::vector<double>> errors_mm, errors_deg;
  for (const auto& r : runs) {
    auto [it, fresh] = rows.try_emplace(r.scenario);
    if (fresh) {
      order.push_back(r.scenario);
      it->second.category = r.category;
      it->second.setting = r.setting;
    }
    TableRow& row = it->second;
    ++row.runs;
    if (r.docked && r.dock_error_mm >= 0) errors_mm[r.scenario].push_back(r.dock_error_mm);
    if (r.docked && r.dock_error_deg >= 0) errors_deg[r.scenario].push_back(r.dock_error_deg);
    if (r.status == "success") {
      ++row.successes;
      if (r.time_to_dock_s >= 0) {
        dock_times[r.scenario].first += r.time_to_dock_s;
        ++dock_times[r.scenario].second;
      }
    } else {
      const std::string reason =
          r.status == "error" ? "error" + (r.failure_reason.empty() ? "" : ": " + r.failure_reason)
                              : (r.failure_reason.empty() ? "unknown" : r.failure_reason);
      ++failures[r.scenario][reason];
    }
  }
  std::vector<TableRow> out;
  for (const auto& name : order) {
    TableRow row = rows[name];
    if (auto d = dock_times.find(name); d != dock_times.end() && d->second.second > 0)
      row.mean_time_to_dock_s = d->second.first / d->second.second;
    for (const auto& [reason, n] : failures[name]) row.failures.emplace_back(reason, n);
    median_and_max(errors_mm[name], row.median_dock_error_mm, row.max_dock_error_mm);
    median_and_max(errors_deg[name], row.median_dock_error_deg, row.max_dock_error_deg);
    out.push_back(std::move(row));
  }
  return out;
}

std::string summary_markdown(const std::string& title, const std::string& command,
                             const std::vector<RunSummary>& runs) {
  std::ostringstream o;
  o << "# " << title << "\n\n";
  if (!command.empty()) o << "Command: `" << command << "`\n\n";
  if (const std::string p = provenance_markdown(runs); !p.empty()) o << p << "\n";
  o << "| Category | Setting | Runs | Successes | Success % | Mean time to dock (s) | Failures by "
       "reason | Dock error median / max (mm) | Dock error median / max (deg) |\n";
  o << "| --- | --- | ---: | ---: | ---: | ---: | --- | ---: | ---: |\n";
  int total = 0, ok = 0;
  double time_sum = 0;
  int time_n = 0;
  std::map<std::string, int> all_failures;
  for (const auto& row : table_rows(runs)) {
    total += row.runs;
    ok += row.successes;
    std::string failures;
    for (const auto& [reason, n] : row.failures) {
      failures += (failures.empty() ? "" : ", ") + fmt::format("{} {}", reason, n);
      all_failures[reason] += n;
    }
    if (row.mean_time_to_dock_s >= 0) {
      time_sum += row.mean_time_to_dock_s * row.successes;
      time_n += row.successes;
    }
    o << "| " << row.category << " | " << row.setting << " | " << row.runs << " | " << row.successes
      << " | " << number(100.0 * row.successes / std::max(1, row.runs), 1) << " | "
      << (row.mean_time_to_dock_s >= 0 ? number(row.mean_time_to_dock_s, 1) : "-") << " | "
      << (failures.empty() ? "-" : failures) << " | "
      << error_cell(row.median_dock_error_mm, row.max_dock_error_mm, 2) << " | "
      << error_cell(row.median_dock_error_deg, row.max_dock_error_deg, 2) << " |\n";
  }
  std::vector<double> all_mm, all_deg;
  for (const auto& r : runs) {
    if (r.docked && r.dock_error_mm >= 0) all_mm.push_back(r.dock_error_mm);
    if (r.docked && r.dock_error_deg >= 0) all_deg.push_back(r.dock_error_deg);
  }
  double all_mm_median = -1, all_mm_max = -1, all_deg_median = -1, all_deg_max = -1;
  median_and_max(all_mm, all_mm_median, all_mm_max);
  median_and_max(all_deg, all_deg_median, all_deg_max);
  std::string failures;
  for (const auto& [reason, n] : all_failures)
    failures += (failures.empty() ? "" : ", ") + fmt::format("{} {}", reason, n);
  o << "| **all** | | " << total << " | " << ok << " | "
    << number(100.0 * ok / std::max(1, total), 1) << " | "
    << (time_n > 0 ? number(time_sum / time_n, 1) : "-") << " | "
    << (failures.empty() ? "-" : failures) << " | " << error_cell(all_mm_median, all_mm_max, 2)
    << " | " << error_cell(all_deg_median, all_deg_max, 2) << " |\n";
  return o.str();
}

}  // namespace dock6d::tools
