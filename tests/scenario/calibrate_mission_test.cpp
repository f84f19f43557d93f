// missions/calibrate.yaml in the sim, on a robot as built (noise
// hardware_built, build seed 3): the arm records views of the tag board on
// the table, solves, and writes calibration.yaml and its dataset into --out.
// The calibration is checked against the world's drawn build (GroundTruth's
// build truth), in the solve's parameterisation (fold_held_offsets: each
// held joint offset folded into what absorbs it); the dataset re-solves
// offline with `dock6d calibrate chain` to the same result.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "app/mission_run.hpp"
#include "calibration/calibration_file.hpp"
#include "calibration/camera_model.hpp"
#include "calibration/synthetic_dataset.hpp"
#include "tests/support/dock6d_cli.hpp"
#include "world/model/chain_io.hpp"
#include "world/sim/sim_world.hpp"

namespace dock6d {
namespace {

namespace fs = std::filesystem;
using Pose = Eigen::Isometry3d;
constexpr double kDeg = M_PI / 180;
constexpr std::uint64_t kBuildSeed = 3;

std::string source(const std::string& rel) { return std::string(DOCK6D_SOURCE_DIR) + "/" + rel; }

// The calibration's errors against the world's drawn build, in the solve's
// parameterisation.
struct Figures {
  double mount_deg, mount_mm, nominal_mount_deg, offset_deg, connection_deg, connection_mm, rms_px;
  std::vector<int> held;
};

// Runs missions/calibrate.yaml on scenario row `row` of
// missions/scenarios/calibration.yaml into `out`; returns the exit code.
int run_calibration(const std::string& row, const fs::path& out) {
  tools::MissionRunOptions o;
  o.mission = source("missions/calibrate.yaml");
  o.world = source("missions/worlds/calibration_board.yaml");
  o.scenario = source("missions/scenarios/calibration.yaml#" + row);
  o.build_seed = kBuildSeed;
  o.out = out.string();
  o.quiet = true;
  return tools::run_robot_mission(o);
}

// The drawn build of the world the mission ran in (same world file, noise
// sizes and build seed: the build does not depend on the run seed).
world::BuildTruth build_truth(const std::string& profile) {
  world::sim::WorldOptions w =
      world::sim::load_world_options(source("missions/worlds/calibration_board.yaml"));
  w.noise = world::sim::noise_profile(w, profile);
  w.build_seed = kBuildSeed;
  return world::sim::SimWorld::create(w)->build_truth();
}

Figures compare(const fs::path& out, const std::string& row) {
  const auto nominal = world::model::load_chain(source("world/data/arm_2modules.yaml"));
  const calibration::CalibrationFile c =
      calibration::read_calibration_file((out / "calibration.yaml").string(), &nominal);
  EXPECT_EQ(c.kind, "chain");
  EXPECT_TRUE(c.ee_T_camera.has_value());
  // The truth as the calibration models it: q_true = q_reported + offset,
  // and the world's encoder reads angle + its offset.
  const world::BuildTruth b = build_truth("hardware_built");
  EXPECT_TRUE(b.has_errors);
  calibration::ChainTruth truth;
  truth.chain = nominal;
  truth.chain.camera_in_end_dock = b.camera_in_end_dock;
  for (std::size_t m = 1; m < nominal.modules.size(); ++m)
    truth.chain.connections[m] = nominal.connections[m] * b.connection_errors[m];
  truth.joint_offsets_rad = Eigen::VectorXd::Zero(nominal.dof());
  for (int j = 0; j < nominal.dof(); ++j) truth.joint_offsets_rad[j] = -b.joint_zero_offsets_rad[j];
  Figures f;
  for (int j = 0; j < nominal.dof(); ++j)
    if (c.joint_offsets_rad[j] == 0) f.held.push_back(j);
  const calibration::ChainTruth eq = calibration::fold_held_offsets(truth, f.held);
  const Pose& mount = eq.chain.camera_in_end_dock;
  f.mount_deg = calibration::rotation_error_rad(*c.ee_T_camera, mount) / kDeg;
  f.mount_mm = calibration::translation_error_m(*c.ee_T_camera, mount) * 1e3;
  f.nominal_mount_deg = calibration::rotation_error_rad(nominal.camera_in_end_dock, mount) / kDeg;
  f.offset_deg = 0;
  for (int j = 0; j < nominal.dof(); ++j)
    f.offset_deg =
        std::max(f.offset_deg, std::abs(c.joint_offsets_rad[j] - eq.joint_offsets_rad[j]) / kDeg);
  f.connection_deg =
      calibration::rotation_error_rad(c.connections[1], eq.chain.connections[1]) / kDeg;
  f.connection_mm =
      calibration::translation_error_m(c.connections[1], eq.chain.connections[1]) * 1e3;
  f.rms_px = c.rms_px;
  std::cout << fmt::format(
      "{}, build seed {}: camera mount {:.3f} deg {:.3f} mm (nominal {:.3f} deg), worst joint "
      "offset {:.3f} deg, connection {:.3f} deg {:.3f} mm, rms {:.3f} px\n",
      row, kBuildSeed, f.mount_deg, f.mount_mm, f.nominal_mount_deg, f.offset_deg, f.connection_deg,
      f.connection_mm, f.rms_px);
  return f;
}

// One hardware_built run shared by the tests (it takes most of their time).
class CalibrateMission : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    out_ = new fs::path(testing::scratch_path("calibrate_mission", "run"));
    exit_code_ = run_calibration("calibration", *out_);
  }
  static void TearDownTestSuite() { delete out_; }
  static fs::path* out_;
  static int exit_code_;
};
fs::path* CalibrateMission::out_ = nullptr;
int CalibrateMission::exit_code_ = -1;

TEST_F(CalibrateMission, RecoversTheDrawnBuild) {
  ASSERT_EQ(exit_code_, 0) << testing::read_text(*out_ / "summary.json");
  for (const char* f :
       {"camera.yaml", "board.yaml", "poses.yaml", "rig.yaml", "gear_play.yaml", "view_000.png"})
    EXPECT_TRUE(fs::exists(*out_ / "dataset" / f)) << f;
  const Figures f = compare(*out_, "calibration");
  EXPECT_EQ(f.held, (std::vector<int>{0, 2, 3, 5}));  // calibration/README.md, what the solve holds
  // What it reaches with the servos' gear play (0.5 deg; docs/results.md):
  // every joint reached against its load, so the side of each joint's play
  // is known (0.045 deg, 0.76 mm, rolls 0.046 deg, 0.22 px on this build;
  // with the fixed approach from below 0.6 deg, 2.7 mm, 0.7 deg, 1.05 px).
  EXPECT_LT(f.mount_deg, 0.15);
  EXPECT_LT(f.mount_deg, 0.5 * f.nominal_mount_deg);
  EXPECT_LT(f.mount_mm, 1.5);
  EXPECT_LT(f.offset_deg, 0.15);
  EXPECT_LT(f.rms_px, 0.4);
}

TEST(CalibrateMissionWithoutGearPlay, MeetsTheIssueTargets) {
  // The same robot (build seed) with servos without gear play.
  const fs::path out = testing::scratch_path("calibrate_mission", "no_gear_play");
  ASSERT_EQ(run_calibration("no-gear-play", out), 0) << testing::read_text(out / "summary.json");
  const Figures f = compare(out, "no-gear-play");
  EXPECT_LT(f.mount_deg, 0.15);
  // The recorder does not know the servos have no play: the solve estimates
  // a half play for every joint whose load changes sign (prior 0.5 deg),
  // which costs the mount's translation some precision (1.03 mm, 0.78 mm
  // with the fixed approach from below).
  EXPECT_LT(f.mount_mm, 1.3);
  EXPECT_LT(f.offset_deg, 0.15);
  EXPECT_LT(f.connection_deg, 0.2);
  EXPECT_LT(f.connection_mm, 0.6);
  EXPECT_LT(f.rms_px, 0.8);
}

TEST_F(CalibrateMission, DatasetResolvesOfflineToTheSameResult) {
  ASSERT_EQ(exit_code_, 0);
  const fs::path offline = testing::scratch_path("calibrate_mission", "offline.yaml");
  ASSERT_EQ(testing::run_dock6d(fmt::format(
                "calibrate chain --data {} --chain {} --out {}", (*out_ / "dataset").string(),
                source("world/data/arm_2modules.yaml"), offline.string())),
            0);
  const auto nominal = world::model::load_chain(source("world/data/arm_2modules.yaml"));
  const auto a =
      calibration::read_calibration_file((*out_ / "calibration.yaml").string(), &nominal);
  const auto b = calibration::read_calibration_file(offline.string(), &nominal);
  EXPECT_LT(calibration::rotation_error_rad(*a.ee_T_camera, *b.ee_T_camera), 1e-9);
  EXPECT_LT(calibration::translation_error_m(*a.ee_T_camera, *b.ee_T_camera), 1e-9);
  EXPECT_LT((a.joint_offsets_rad - b.joint_offsets_rad).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_NEAR(a.rms_px, b.rms_px, 1e-9);
  EXPECT_NEAR(a.intrinsics.fx, b.intrinsics.fx, 1e-6);
}

// A mission that names a calibration file (relative to itself) and waits.
fs::path write_mission_with_calibration(const fs::path& dir, const std::string& calibration) {
  fs::create_directories(dir);
  const fs::path mission = dir / "wait.yaml";
  std::ofstream(mission) << "mission: wait-calibrated\ncalibration: " << calibration
                         << "\ntree:\n  wait: {duration_s: 0.2}\n";
  return mission;
}

nlohmann::json run_wait(const fs::path& mission, const std::string& calibration_flag,
                        const fs::path& out, int* exit_code) {
  tools::MissionRunOptions o;
  o.mission = mission.string();
  o.world = source("missions/worlds/calibration_board.yaml");
  o.scenario = source("missions/scenarios/calibration.yaml#calibration");
  o.build_seed = kBuildSeed;
  o.calibration = calibration_flag;
  o.out = out.string();
  o.quiet = true;
  *exit_code = tools::run_robot_mission(o);
  return nlohmann::json::parse(testing::read_text(out / "summary.json"));
}

TEST_F(CalibrateMission, TheMissionsCalibrationKeyIsUsedAndTheFlagOverridesIt) {
  ASSERT_EQ(exit_code_, 0);
  const fs::path dir = testing::scratch_path("calibrate_mission", "key");
  fs::create_directories(dir / "cal");
  {
    // The run's calibration with the camera mount moved 10 mm along x (the
    // 4th number of ee_T_camera), so that which file a run used shows.
    std::string text = testing::read_text(*out_ / "calibration.yaml");
    const std::size_t at = text.find("ee_T_camera: [");
    ASSERT_NE(at, std::string::npos);
    std::size_t p = at + 14;
    for (int i = 0; i < 3; ++i) p = text.find(',', p) + 1;
    const std::size_t end = text.find(',', p);
    text.replace(p, end - p, fmt::format(" {:.17g}", std::stod(text.substr(p, end - p)) + 0.01));
    std::ofstream(dir / "cal" / "mine.yaml") << text;
  }
  const fs::path mission = write_mission_with_calibration(dir / "missions", "../cal/mine.yaml");
  int code = -1;
  // From another working directory: the key is resolved against the mission's folder.
  const fs::path cwd = fs::current_path();
  fs::current_path(fs::temp_directory_path());
  const nlohmann::json keyed = run_wait(mission, "", dir / "out_key", &code);
  fs::current_path(cwd);
  EXPECT_EQ(code, 0) << keyed.dump();
  EXPECT_EQ(keyed["calibration_file"],
            (dir / "missions" / ".." / "cal" / "mine.yaml").lexically_normal().string());
  EXPECT_EQ(keyed["calibration_error"]["given"], "calibration");
  EXPECT_GT(keyed["calibration_error"]["camera_mount_mm"].get<double>(), 7.0);
  // --calibration wins over the key: the run's own file, mount within 4 mm.
  const nlohmann::json flagged =
      run_wait(mission, (*out_ / "calibration.yaml").string(), dir / "out_flag", &code);
  EXPECT_EQ(code, 0);
  EXPECT_EQ(flagged["calibration_file"], (*out_ / "calibration.yaml").string());
  EXPECT_LT(flagged["calibration_error"]["camera_mount_mm"].get<double>(), 4.0);
}

TEST(CalibrateMissionInput, AMissingCalibrationFileIsABadMissionAtItsKey) {
  const fs::path dir = testing::scratch_path("calibrate_mission", "missing_key");
  const fs::path mission = write_mission_with_calibration(dir, "nowhere.yaml");
  int code = -1;
  const nlohmann::json s = run_wait(mission, "", dir / "out", &code);
  EXPECT_EQ(code, 2);
  EXPECT_EQ(s["failure_reason"], "invalid_mission");
  EXPECT_NE(s["failure_message"].get<std::string>().find(mission.string() +
                                                         ":2:14: cannot read calibration file"),
            std::string::npos)
      << s["failure_message"];
}

TEST(CalibrateMissionInput, WithoutOutTheSolveFailsWithTheReason) {
  // No --out: nowhere to write the dataset; the run fails with no_output
  // after recording (a short pose set keeps it quick).
  const fs::path mission = testing::scratch_path("calibrate_mission", "short.yaml");
  {
    std::ofstream f(mission);
    f << "mission: short\ntree:\n  sequence:\n"
         "    - record_calibration_views: {views: 3, min_spread_deg: 0, out: views}\n"
         "    - solve_calibration: {views: \"{views}\"}\n";
  }
  tools::MissionRunOptions o;
  o.mission = mission.string();
  o.world = source("missions/worlds/calibration_board.yaml");
  o.scenario = source("missions/scenarios/calibration.yaml#calibration");
  o.quiet = true;
  EXPECT_EQ(tools::run_robot_mission(o), 1);
}

}  // namespace
}  // namespace dock6d
