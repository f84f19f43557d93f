// Running the dock6d command from a test, as a user runs it: a fresh
// scratch directory per test process, the exit code, a whole file's text,
// the rig's columns of a run's telemetry.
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

// The whole text of a file ("" if it cannot be read).
std::string read_text(const std::filesystem::path& p);

// The first columns of a run's telemetry.csv (t_s, rig_angle_rad,
// wheel_speed_rad_s), one per row; empty if the file cannot be read.
struct RigSample {
  double t_s, rig_angle_rad, wheel_speed_rad_s;
};
std::vector<RigSample> read_rig_telemetry(const std::filesystem::path& telemetry_csv);

}  // namespace dock6d::testing
