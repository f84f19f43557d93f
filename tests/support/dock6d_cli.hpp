// Running the dock6d command from a test, as a user runs it: a fresh
// scratch directory per test process, the exit code, a whole file's text,
// a batch's results as two batches of the same runs share them, the rig's
// columns of a run's telemetry.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace dock6d::testing {

// <tmp>/dock6d_<group>_<pid>/<name>, emptied, its parent created (the
// command creates the directory itself when it is an --out).
std::filesystem::path scratch_path(const std::string& group, const std::string& name);

// Runs `DOCK6D_BINARY args` with stdout and stderr to `log` (default: thrown
// away); returns the exit code, or -1 if the command did not exit normally.
int run_dock6d(const std::string& args, const std::filesystem::path& log = "/dev/null");

// A shell command's exit code (-1 if it did not exit normally) and all it
// printed, stdout and stderr together.
struct ShellRun {
  int code = -1;
  std::string out;
};
ShellRun run_shell(const std::string& command);

// The whole text of a file ("" if it cannot be read).
std::string read_text(const std::filesystem::path& p);

// The first `rows` (1 to 3) rows of Table I as a scenario file: C-1 near,
// C-2 left, C-2 right, one run each, stopped after 4 s simulated (real
// `dock6d run`s that a batch test can afford).
std::string tiny_table1(int rows);

// A batch folder's results.csv without its wall-time column, and its
// summary.md with the folder's path made DIR and the wall-time line left
// out: what must be the same, byte for byte, for two batches of the same
// runs (other job counts, shards merged, a batch resumed).
std::string results_without_wall_time(const std::filesystem::path& batch_folder);
std::string summary_without_wall_time(const std::filesystem::path& batch_folder);

// The first columns of a run's telemetry.csv (t_s, rig_angle_rad,
// wheel_speed_rad_s), one per row; empty if the file cannot be read.
struct RigSample {
  double t_s, rig_angle_rad, wheel_speed_rad_s;
};
std::vector<RigSample> read_rig_telemetry(const std::filesystem::path& telemetry_csv);

}  // namespace dock6d::testing
