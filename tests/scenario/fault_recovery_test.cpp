// Whole missions under the two faults of issue 15's "Measured today" (C-2
// left, seed 4444, hardware_like, missions/dock.yaml), each of which ended
// in a 240 s `timeout` before the skills told the fault apart:
//   - a 60 s camera blackout from t = 20 s: centring held the wheel still
//     and failed with camera_silent (it used to jump the wheel blind, 6 to
//     15.6 rad/s, and fling the rig round); the mission did not time out;
//   - the wheel stuck for good from t = 1 s: wheel_fault within seconds.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/mission_run.hpp"

namespace dock6d {
namespace {

namespace fs = std::filesystem;

struct MissionRecord {
  nlohmann::json summary;
  std::string trace;
  std::vector<std::pair<double, double>> wheel;  // t_s, wheel_speed_rad_s
};

MissionRecord run_with_faults(const std::string& name, const std::string& faults) {
  const fs::path dir = fs::temp_directory_path() / ("dock6d_fault_recovery_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "faults.yaml") << faults;
  tools::MissionRunOptions o;
  o.mission = std::string(DOCK6D_SOURCE_DIR) + "/missions/dock.yaml";
  o.scenario = std::string(DOCK6D_SOURCE_DIR) + "/missions/scenarios/table1.yaml#C-2 left";
  o.seed = 4444;
  o.noise = "hardware_like";
  o.faults = (dir / "faults.yaml").string();
  o.out = (dir / "out").string();
  o.quiet = true;
  o.telemetry_period_s = 0.1;
  tools::run_robot_mission(o);
  MissionRecord r;
  r.summary = nlohmann::json::parse(std::ifstream(dir / "out" / "summary.json"));
  std::stringstream trace;
  trace << std::ifstream(dir / "out" / "trace.jsonl").rdbuf();
  r.trace = trace.str();
  std::ifstream csv(dir / "out" / "telemetry.csv");
  std::string line;
  std::getline(csv, line);  // t_s,rig_angle_rad,wheel_speed_rad_s,...
  while (std::getline(csv, line)) {
    std::stringstream row(line);
    std::string t, rig, wheel;
    std::getline(row, t, ',');
    std::getline(row, rig, ',');
    std::getline(row, wheel, ',');
    r.wheel.emplace_back(std::stod(t), std::stod(wheel));
  }
  return r;
}

TEST(FaultRecovery, CameraBlackoutHoldsTheWheelAndSaysCameraSilent) {
  const MissionRecord r = run_with_faults(
      "blackout", "faults:\n  - {type: camera_blackout, start_s: 20, duration_s: 60}\n");
  EXPECT_NE(r.summary["failure_reason"], "timeout") << r.summary.dump();
  EXPECT_NE(r.trace.find("\"code\":\"camera_silent\",\"message\":\"no camera frame for 20.0 s "
                         "while centring"),
            std::string::npos);
  // Centring holds the wheel still through the dark (it used to jump it
  // between 6 and 15.6 rad/s).
  double lo = 1e9, hi = -1e9;
  for (const auto& [t, w] : r.wheel)
    if (t > 21 && t < 39.5) lo = std::min(lo, w), hi = std::max(hi, w);
  EXPECT_LT(hi - lo, 0.5) << lo << " to " << hi;
  // The camera is back at t = 80 s and the last attempt docks.
  EXPECT_EQ(r.summary["status"], "success") << r.summary.dump();
}

TEST(FaultRecovery, StuckWheelIsReportedAsWheelFaultWithinSeconds) {
  const MissionRecord r =
      run_with_faults("stuck", "faults:\n  - {type: wheel_stuck, start_s: 1}\n");
  EXPECT_EQ(r.summary["status"], "failure");
  EXPECT_EQ(r.summary["failure_reason"], "wheel_fault") << r.summary.dump();
  EXPECT_LT(r.summary["sim_time_s"].get<double>(), 30.0);
}

}  // namespace
}  // namespace dock6d
