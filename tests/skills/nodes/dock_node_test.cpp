// The dock's capture search (skills/nodes/dock_node.cpp, `dock`
// with search_m): when the approach comes in a few mm off (the rig turned
// under the arm, a joint's encoder a little off) and misses the 4 mm capture
// envelope, the dock node pecks across the bar and latches. The misses are
// made on purpose here: a miscalibrated encoder (the fault plan's
// encoder_offset: what the joint reads and what it is commanded are both
// off by the same angle) puts the end dock 4-6 mm off the located target in
// the ideal world, deterministically. (With hardware_like noise misses have
// become rare since the rig stopped walking under the arm, and the seeds
// that missed no longer do.) On a tilted dock (C-3 right) a miss ends in
// the air beside the face, and the search starts all the same.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "app/results.hpp"
#include "tests/support/dock6d_cli.hpp"

namespace dock6d {
namespace {

namespace fs = std::filesystem;
const std::string kSrc = DOCK6D_SOURCE_DIR;

fs::path scratch(const std::string& name) {
  const fs::path p = testing::scratch_path("hw", name);
  fs::create_directories(p);
  return p;
}

// missions/dock.yaml (or `mission`, a changed copy of it) on one
// table1.yaml row and seed under hardware_like.
struct HwRun {
  int rc = -1;
  tools::RunSummary summary;
  std::string log, trace;
  fs::path out;  // the run's folder (summary.json, telemetry.csv, ...)
};
// A miscalibrated joint: the fault plan's encoder_offset.
struct Miscalibrated {
  int joint = -1;  // -1: none
  double offset_deg = 0;
};
HwRun run_dock(const std::string& row, int seed, const std::string& name,
               const std::string& mission = "", const std::string& noise = "hardware_like",
               Miscalibrated joint = {}) {
  const fs::path out = scratch(name);
  std::string file = kSrc + "/missions/dock.yaml";
  if (!mission.empty()) {
    file = (out / "dock.yaml").string();
    std::ofstream f(file);
    f << mission;
  }
  std::string faults;
  if (joint.joint >= 0) {
    const fs::path plan = out / "faults.yaml";
    std::ofstream f(plan);
    f << "faults:\n  - {type: encoder_offset, joint: " << joint.joint
      << ", offset_deg: " << joint.offset_deg << "}\n";
    faults = " --faults " + plan.string();
  }
  HwRun r;
  r.rc = testing::run_dock6d("run " + file + " --world " + kSrc + "/missions/worlds/default.yaml" +
                                 " --noise " + noise + " --scenario '" + kSrc +
                                 "/missions/scenarios/table1.yaml#" + row + "' --seed " +
                                 std::to_string(seed) + faults + " --out " + (out / "run").string(),
                             out / "log.txt");
  r.summary = tools::read_summary_json((out / "run" / "summary.json").string());
  r.log = testing::read_text(out / "log.txt");
  r.trace = testing::read_text(out / "run" / "trace.jsonl");
  r.out = out / "run";
  return r;
}
void expect_docked_and_lifted(const HwRun& r) {
  const tools::RunSummary& s = r.summary;
  EXPECT_EQ(r.rc, 0) << s.failure_reason << ": " << s.failure_message;
  EXPECT_EQ(s.status, "success") << s.failure_reason << ": " << s.failure_message;
  EXPECT_TRUE(s.docked && s.lifted) << r.log;
}

// C-1 near, ideal noise, the second joint's encoder 1.5 deg off: the
// approach touches 4.5 mm off the dock centre.
const Miscalibrated kSecondJoint{1, 1.5};

TEST(HwDockSearch, AMissDocksOnTheSearch) {
  const HwRun r = run_dock("C-1 near", 1003, "c1near_1003_enc", "", "ideal", kSecondJoint);
  const std::string& log = r.log;
  expect_docked_and_lifted(r);
  EXPECT_LT(r.summary.dock_error_mm, 6.0);
  // The approach missed in contact, and the search found the envelope.
  EXPECT_NE(log.find("lateral offset 4.5 mm exceeds 4.0 mm: searching across the bar"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("latched on the search"), std::string::npos) << log;
}

TEST(HwDockSearch, OffByDefault) {
  // Without search_m the dock fails at once with dock_miss, as before.
  std::string mission = testing::read_text(kSrc + "/missions/dock.yaml");
  const std::string key = ", search_m:";
  const auto at = mission.find(key);
  ASSERT_NE(at, std::string::npos) << "missions/dock.yaml no longer sets search_m";
  mission.erase(at, mission.find('}', at) - at);
  const HwRun r =
      run_dock("C-1 near", 1003, "c1near_1003_enc_nosearch", mission, "ideal", kSecondJoint);
  EXPECT_EQ(r.log.find("searching across the bar"), std::string::npos);
  // The first dock fails with dock_miss (the mission's retry may dock later).
  EXPECT_NE(r.trace.find("\"code\":\"dock_miss\""), std::string::npos) << r.log;
}

TEST(HwDockSearch, AMissInTheAirBesideATiltedDockSearchesToo) {
  // C-3 right, ideal noise, the last joint's encoder 2 deg off the other
  // way: the approach and the probe end 7.3 mm off, in the air beside the
  // tilted face. (The search does not catch this one: on the tilted dock
  // the pecks go across the bar while the miss lies along the slope; see
  // docs/results.md.)
  std::string mission = testing::read_text(kSrc + "/missions/dock.yaml");
  const auto limit = mission.find("max_time_s: 900");
  if (limit != std::string::npos) mission.replace(limit, 15, "max_time_s: 80");
  const HwRun r = run_dock("C-3 right", 8001, "c3right_8001_enc", mission, "ideal", {5, -2.0});
  EXPECT_NE(r.log.find("(no contact): searching across the bar"), std::string::npos) << r.log;
}

// The probe: an approach that ends short of the face without touching (the
// located depth a few mm off: C-3 back, seed 5047, missed this way on every
// attempt until the mission ran out of time) goes on down the axis and
// latches at the touch; with probe_m 0 the same seed misses at the end of
// its first approach.
std::string dock_mission_with(const std::string& dock_params) {
  std::string mission = testing::read_text(kSrc + "/missions/dock.yaml");
  const std::string key = "search_m: 0.028";
  const auto at = mission.find(key);
  if (at == std::string::npos) return "";
  mission.replace(at, key.size(), key + dock_params);
  return mission;
}

TEST(HwDockSearch, AnApproachThatStopsShortGoesOnDownTheAxisAndLatches) {
  const HwRun r = run_dock("C-3 back", 5047, "c3back_5047");
  const std::string& log = r.log;
  expect_docked_and_lifted(r);
  const auto probe = log.find("no contact at the end of the approach: on down the axis up to 6 mm");
  ASSERT_NE(probe, std::string::npos) << log;
  // The next thing the dock node says is that it latched.
  const auto next = log.find("dock[", log.find('\n', probe));
  ASSERT_NE(next, std::string::npos) << log;
  EXPECT_EQ(log.substr(log.find(": ", next) + 2, 8), "latched\n") << log;

  std::string mission = dock_mission_with(", probe_m: 0");
  ASSERT_FALSE(mission.empty()) << "missions/dock.yaml no longer sets search_m: 0.028";
  // The first approach is all this needs to see.
  const auto limit = mission.find("max_time_s: 900");
  if (limit != std::string::npos) mission.replace(limit, 15, "max_time_s: 75");
  const std::string log_off = run_dock("C-3 back", 5047, "c3back_5047_noprobe", mission).log;
  EXPECT_EQ(log_off.find("on down the axis"), std::string::npos) << log_off;
  EXPECT_NE(log_off.find("the docks are not in contact (no contact)"), std::string::npos)
      << log_off;
}

// missions/dock.yaml with its close look's pixel-aspect fit off (the
// tilt of an oblique tag then comes out as the nominal intrinsics make it).
std::string dock_mission_without_aspect_fit() {
  std::string mission = testing::read_text(kSrc + "/missions/dock.yaml");
  const std::string fine = "locate: {out: target, samples: 8}";
  const auto at = mission.find(fine);
  if (at == std::string::npos) return "";
  return mission.replace(at, fine.size(), "locate: {out: target, samples: 8, fit_aspect: false}");
}

TEST(HwDockSearch, AMissInContactLeavesTheWheelAsItIs) {
  // C-3 right, hardware_like seed 8058, the close look without the pixel
  // aspect fit: the docks meet edge first (the tilt is located 3 deg off)
  // and the latch fails in contact. The touch stopped
  // the arm and took its momentum; the wheel was 1.7 rad/s below its base
  // speed, holding the arm's share. Putting the wheel back at its base
  // speed then (as a servo stop would want) kicked the rig 0.88 deg round
  // in the next 1.5 s, carrying the target 7 mm across the bar before the
  // first peck. Left as it is, the rig turns 0.29 deg.
  std::string mission = dock_mission_without_aspect_fit();
  const auto limit = mission.find("max_time_s: 900");
  ASSERT_NE(limit, std::string::npos) << "missions/dock.yaml's close look or time limit changed";
  mission.replace(limit, 15, "max_time_s: 76");
  const HwRun r = run_dock("C-3 right", 8058, "c3right_8058_touch", mission);
  const std::string miss = "] info /sequence/recover[0]/sequence/dock[9]: latch failed";
  const auto at = r.log.find(miss);
  ASSERT_NE(at, std::string::npos) << r.log;
  const double t_miss = std::stod(r.log.substr(r.log.rfind("[t=", at) + 3));
  const auto rows = testing::read_rig_telemetry(r.out / "telemetry.csv");
  const testing::RigSample* before = nullptr;
  double turn = 0, wheel_step = 0;
  for (const testing::RigSample& row : rows) {
    if (row.t_s <= t_miss - 0.05) before = &row;
    if (!before || row.t_s < t_miss || row.t_s > t_miss + 1.5) continue;
    turn = std::max(turn, std::abs(row.rig_angle_rad - before->rig_angle_rad));
    if (row.t_s <= t_miss + 0.2)
      wheel_step =
          std::max(wheel_step, std::abs(row.wheel_speed_rad_s - before->wheel_speed_rad_s));
  }
  ASSERT_NE(before, nullptr);
  EXPECT_LT(wheel_step, 0.5) << "the wheel was stepped at the miss (rad/s)";
  EXPECT_LT(turn * 180 / M_PI, 0.5) << "the rig turned after the miss (deg)";
}

// The roll and pitch (deg) of the target dock the first `locate` with
// `samples` reports in a run's log.
std::array<double, 2> located_roll_pitch(const std::string& log, int samples) {
  const std::string key = fmt::format(" of {} samples", samples);
  const auto at = log.find(key);
  if (at == std::string::npos) return {NAN, NAN};
  const auto rpy = log.rfind("rpy [", at);
  double roll = NAN, pitch = NAN;
  std::sscanf(log.c_str() + rpy, "rpy [%lf %lf", &roll, &pitch);
  return {roll, pitch};
}

TEST(HwDockSearch, LocateFitsThePixelAspectOfAnObliqueTag) {
  // C-3 right, hardware_like seed 8058: the camera's fx is 2.1 % above its
  // nominal value and fy 1.0 % below. Seen 17 deg oblique from the search
  // pose, the tag's tilt comes out 3-4 deg off with the nominal intrinsics
  // (the docks met edge first and the run timed out); with the aspect
  // fitted to the corners (1.035 against the true 1.031) it is within 1 deg
  // of what the ideal camera sees.
  std::string mission = testing::read_text(kSrc + "/missions/dock.yaml");
  const auto limit = mission.find("max_time_s: 900");
  ASSERT_NE(limit, std::string::npos);
  mission.replace(limit, 15, "max_time_s: 54");
  std::string nominal = dock_mission_without_aspect_fit();
  ASSERT_FALSE(nominal.empty()) << "missions/dock.yaml's close look changed";
  nominal.replace(nominal.find("max_time_s: 900"), 15, "max_time_s: 54");
  const HwRun fitted = run_dock("C-3 right", 8058, "c3right_8058_aspect", mission);
  const HwRun plain = run_dock("C-3 right", 8058, "c3right_8058_noaspect", nominal);
  const HwRun ideal = run_dock("C-3 right", 8058, "c3right_8058_ideal", mission, "ideal");
  const auto f = located_roll_pitch(fitted.log, 8), p = located_roll_pitch(plain.log, 8),
             i = located_roll_pitch(ideal.log, 8);
  ASSERT_FALSE(std::isnan(f[1]) || std::isnan(p[1]) || std::isnan(i[1]))
      << fitted.log << plain.log << ideal.log;
  EXPECT_NE(fitted.log.find("pixel aspect x 1.03"), std::string::npos) << fitted.log;
  const auto close_look = plain.log.find(" of 8 samples");
  ASSERT_NE(close_look, std::string::npos);
  EXPECT_EQ(plain.log.substr(close_look, plain.log.find('\n', close_look) - close_look)
                .find("pixel aspect"),
            std::string::npos);
  const double fitted_off = std::hypot(f[0] - i[0], f[1] - i[1]),
               plain_off = std::hypot(p[0] - i[0], p[1] - i[1]);
  EXPECT_LT(fitted_off, 1.0) << "roll/pitch " << f[0] << " " << f[1] << " against " << i[0] << " "
                             << i[1];
  EXPECT_GT(plain_off, 2.5) << "roll/pitch " << p[0] << " " << p[1] << " against " << i[0] << " "
                            << i[1];
}

}  // namespace
}  // namespace dock6d
