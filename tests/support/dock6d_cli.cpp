// See dock6d_cli.hpp.
#include "tests/support/dock6d_cli.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace dock6d::testing {

std::filesystem::path scratch_path(const std::string& group, const std::string& name) {
  const std::filesystem::path p = std::filesystem::temp_directory_path() /
                                  ("dock6d_" + group + "_" + std::to_string(getpid())) / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p.parent_path());
  return p;
}

int run_dock6d(const std::string& args, const std::filesystem::path& log) {
  const std::string command =
      std::string(DOCK6D_BINARY) + " " + args + " > '" + log.string() + "' 2>&1";
  const int rc = std::system(command.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

ShellRun run_shell(const std::string& command) {
  FILE* p = popen(("( " + command + " ) 2>&1").c_str(), "r");
  ShellRun r;
  if (!p) return r;
  std::array<char, 4096> buf{};
  while (std::size_t n = fread(buf.data(), 1, buf.size(), p)) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string tiny_table1(int rows) {
  static const char* kRows[] = {
      "  - {name: C-1 near, category: C-1, setting: near, seed: 1001,\n"
      "     target: {position_m: [0.50, 0.0, 0.0], rpy_deg: [0, 0, 90]},\n"
      "     arm_start_deg: [80.0, 0, -80.0, -80.0, 0, 80.0]}\n",
      "  - {name: C-2 left, category: C-2, setting: left, seed: 3001, rig_start_deg: 9.6,\n"
      "     target: {position_m: [0.50, 0.0, 0.0], rpy_deg: [0, 0, 90]}}\n",
      "  - {name: C-2 right, category: C-2, setting: right, seed: 4001, rig_start_deg: -9.6,\n"
      "     target: {position_m: [0.50, 0.0, 0.0], rpy_deg: [0, 0, 90]}}\n"};
  std::string text =
      "defaults: {noise: ideal, runs: 1, rig_start_deg: 3.0, time_limit_s: 4}\nscenarios:\n";
  for (int r = 0; r < rows && r < 3; ++r) text += kRows[r];
  return text;
}

std::string results_without_wall_time(const std::filesystem::path& batch_folder) {
  constexpr int kWallTimeColumn = 6;
  std::ifstream in(batch_folder / "results.csv");
  std::string line, all;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string field, kept;
    for (int col = 0; std::getline(ss, field, ','); ++col)
      if (col != kWallTimeColumn) kept += field + ",";
    all += kept + "\n";
  }
  return all;
}

std::string summary_without_wall_time(const std::filesystem::path& batch_folder) {
  std::string text = read_text(batch_folder / "summary.md");
  const std::string path = batch_folder.string();
  for (std::size_t at; (at = text.find(path)) != std::string::npos;)
    text.replace(at, path.size(), "DIR");
  std::stringstream in(text);
  std::string line, kept;
  while (std::getline(in, line))
    if (line.find(" at a time, wall time ") == std::string::npos) kept += line + "\n";
  return kept;
}

std::vector<RigSample> read_rig_telemetry(const std::filesystem::path& telemetry_csv) {
  std::ifstream in(telemetry_csv);
  std::string line;
  std::getline(in, line);  // header
  std::vector<RigSample> rows;
  while (std::getline(in, line)) {
    RigSample r{};
    if (std::sscanf(line.c_str(), "%lf,%lf,%lf", &r.t_s, &r.rig_angle_rad, &r.wheel_speed_rad_s) ==
        3)
      rows.push_back(r);
  }
  return rows;
}

}  // namespace dock6d::testing
