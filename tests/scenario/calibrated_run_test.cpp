// Docking on a robot as built (noise profile hardware_built), with and
// without its calibration: `dock6d calibrate sim-dataset` records the
// board images and joint angles of build seed 3, `dock6d calibrate chain`
// solves them, and `dock6d run --calibration` docks with the result, closer
// than the nominal model does. A calibration file that cannot be used is
// exit 2 with the file named, for run and for batch.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "app/results.hpp"
#include "tests/support/dock6d_cli.hpp"

namespace dock6d {
namespace {

namespace fs = std::filesystem;
const std::string kSrc = DOCK6D_SOURCE_DIR;
const std::string kDock = kSrc + "/missions/dock.yaml";
const std::string kChain = kSrc + "/world/data/arm_2modules.yaml";
const std::string kNearRow = "'" + kSrc + "/missions/scenarios/table1.yaml#C-1 near'";

fs::path scratch(const std::string& name) { return testing::scratch_path("calibrated_run", name); }

// The chain calibration of build seed `build` (25 views), made as a user
// makes it; the path of calibration.yaml.
fs::path calibrate_build(int build) {
  const fs::path data = scratch("data" + std::to_string(build));
  const fs::path cal = data.parent_path() / ("cal" + std::to_string(build) + ".yaml");
  const fs::path log = data.parent_path() / "calibrate.log";
  EXPECT_EQ(testing::run_dock6d("calibrate sim-dataset --noise hardware_built --build-seed " +
                                    std::to_string(build) + " --out " + data.string(),
                                log),
            0)
      << testing::read_text(log);
  EXPECT_EQ(testing::run_dock6d("calibrate chain --data " + data.string() + " --chain " + kChain +
                                    " --out " + cal.string(),
                                log),
            0)
      << testing::read_text(log);
  return cal;
}

TEST(CalibratedRun, TheCalibratedBuildDocksCloserThanTheNominalModel) {
  const fs::path cal = calibrate_build(3);
  const std::string run = "run " + kDock + " --scenario " + kNearRow +
                          " --seed 1001 --noise hardware_built --build-seed 3";
  const fs::path nominal_out = scratch("nominal");
  const fs::path calibrated_out = scratch("calibrated");
  testing::run_dock6d(run + " --out " + nominal_out.string());
  const int rc = testing::run_dock6d(run + " --calibration " + cal.string() + " --out " +
                                     calibrated_out.string());
  const tools::RunSummary n = tools::read_summary_json((nominal_out / "summary.json").string());
  const tools::RunSummary c = tools::read_summary_json((calibrated_out / "summary.json").string());
  EXPECT_EQ(rc, 0) << c.failure_reason << ": " << c.failure_message;
  EXPECT_EQ(c.status, "success") << c.failure_reason << ": " << c.failure_message;
  EXPECT_EQ(c.calibration_file, cal.string());
  ASSERT_GE(c.dock_error_mm, 0);
  ASSERT_GE(n.dock_error_mm, 0) << "the nominal run came nowhere near";
  // Measured at this commit: nominal 3.80 mm 3.29 deg, calibrated 1.47 mm 0.50 deg.
  EXPECT_LT(c.dock_error_mm, n.dock_error_mm);
  EXPECT_LT(c.dock_error_deg, 0.5 * n.dock_error_deg);

  // What the skills were given against the drawn build.
  ASSERT_TRUE(n.calibration_error && c.calibration_error);
  EXPECT_EQ(n.calibration_error->given, "nominal");
  EXPECT_EQ(c.calibration_error->given, "calibration");
  EXPECT_GT(n.calibration_error->intrinsics_max_px, 10);  // k1 -0.08 +- 0.04 left out
  EXPECT_LT(c.calibration_error->intrinsics_max_px, 1);
  EXPECT_LT(c.calibration_error->camera_mount_mm, n.calibration_error->camera_mount_mm);
  // The roll joints' offsets are estimated (the pitch joints' are held,
  // their effect carried by the mount and the connection).
  ASSERT_EQ(c.calibration_error->joint_offset_deg.size(), 6u);
  EXPECT_LT(std::abs(c.calibration_error->joint_offset_deg[1]), 0.1);
  EXPECT_LT(std::abs(c.calibration_error->joint_offset_deg[4]), 0.1);
}

TEST(CalibratedRun, AMissingOrForeignCalibrationFileIsExitTwoNamingIt) {
  const fs::path missing = scratch("missing.yaml");
  const fs::path out = scratch("missing_out");
  const fs::path log = out.parent_path() / "missing.log";
  EXPECT_EQ(testing::run_dock6d("run " + kDock + " --scenario " + kNearRow +
                                    " --noise hardware_built --calibration " + missing.string() +
                                    " --out " + out.string(),
                                log),
            2);
  EXPECT_NE(testing::read_text(log).find(missing.string()), std::string::npos)
      << testing::read_text(log);
  const tools::RunSummary s = tools::read_summary_json((out / "summary.json").string());
  EXPECT_EQ(s.status, "error");
  EXPECT_EQ(s.failure_reason, "invalid_calibration");

  // A chain calibration of a three-module arm for the two-module one.
  const fs::path foreign = scratch("foreign.yaml");
  {
    std::ofstream f(foreign);
    const std::string identity = "[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]";
    f << "kind: chain\nrms_px: 0.2\nee_T_camera: " << identity << "\nbase_T_board: " << identity
      << "\nintrinsics: {width: 640, height: 480, fx: 500, fy: 500, cx: 319.5, cy: 239.5, "
         "distortion: [0, 0, 0, 0, 0]}\n"
         "chain: {name: arm_3modules, dof: 9, modules: 3}\njoint_names: []\n"
         "joint_offsets_rad: [0, 0, 0, 0, 0, 0, 0, 0, 0]\nconnections:\n"
      << "  - {module: 1, matrix: " << identity << "}\n  - {module: 2, matrix: " << identity
      << "}\n";
  }
  const fs::path out2 = scratch("foreign_out");
  const fs::path log2 = out2.parent_path() / "foreign.log";
  EXPECT_EQ(testing::run_dock6d("run " + kDock + " --scenario " + kNearRow + " --calibration " +
                                    foreign.string() + " --out " + out2.string(),
                                log2),
            2);
  const std::string text = testing::read_text(log2);
  EXPECT_NE(text.find(foreign.string() + ":"), std::string::npos) << text;
  EXPECT_NE(text.find("written for chain 'arm_3modules'"), std::string::npos) << text;

  // batch passes it to every run, which refuses it the same way.
  const fs::path one_row = scratch("one_row.yaml");
  std::ofstream(one_row) << "scenarios:\n  - name: C-1 near\n    category: C-1\n"
                            "    target: {position_m: [0.50, 0.0, 0.0], rpy_deg: [0, 0, 90]}\n"
                            "    runs: 1\n    seed: 1001\n";
  const fs::path batch = scratch("batch");
  testing::run_dock6d("batch " + kDock + " --scenarios " + one_row.string() +
                      " --jobs 1 --calibration " + foreign.string() + " --out " + batch.string());
  const tools::RunSummary b =
      tools::read_summary_json((batch / "runs" / "C-1_near_1001" / "summary.json").string());
  EXPECT_EQ(b.failure_reason, "invalid_calibration");
  EXPECT_NE(testing::read_text(batch / "summary.md").find(foreign.string()), std::string::npos);
}

}  // namespace
}  // namespace dock6d
