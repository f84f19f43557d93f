// summary.json round trip, results.csv columns, Table I summary.
#include "app/results.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "tests/support/dock6d_cli.hpp"

namespace dock6d::tools {
namespace {

RunSummary run(const std::string& scenario, const std::string& cat, const std::string& setting,
               std::uint64_t seed, const std::string& status, const std::string& reason,
               double t_dock) {
  RunSummary s;
  s.mission = "dock";
  s.scenario = scenario;
  s.category = cat;
  s.setting = setting;
  s.seed = seed;
  s.status = status;
  s.failure_reason = reason;
  s.time_to_dock_s = t_dock;
  s.sim_time_s = t_dock + 3;
  s.docked = status == "success";
  s.lifted = status == "success";
  return s;
}

// An empty folder for one test's files (<tmp>/dock6d_results_<pid>/<name>).
std::filesystem::path fresh_dir(const std::string& name) {
  const std::filesystem::path dir = testing::scratch_path("results", name);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(Results, SummaryJsonRoundTrips) {
  const std::filesystem::path dir = fresh_dir("round_trip");
  RunSummary s = run("C-1 near", "C-1", "near", 42, "failure", "dock_miss", -1);
  s.dock_error_mm = 4.25;
  s.dock_error_deg = 1.5;
  s.wall_time_s = 0.75;
  s.interrupted = true;
  const std::string path = (dir / "summary.json").string();
  write_summary_json(path, s);
  const RunSummary r = read_summary_json(path);
  EXPECT_EQ(r.scenario, "C-1 near");
  EXPECT_EQ(r.seed, 42u);
  EXPECT_EQ(r.status, "failure");
  EXPECT_EQ(r.failure_reason, "dock_miss");
  EXPECT_DOUBLE_EQ(r.dock_error_mm, 4.25);
  EXPECT_DOUBLE_EQ(r.wall_time_s, 0.75);
  EXPECT_TRUE(r.interrupted);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  EXPECT_THROW(read_summary_json((dir / "missing.json").string()), std::runtime_error);
  std::ofstream(dir / "bad.json") << "{\"status\": ";
  EXPECT_THROW(read_summary_json((dir / "bad.json").string()), std::runtime_error);
}

TEST(Results, BuildSeedIsWrittenOnlyWhenSet) {
  const std::string path = (fresh_dir("build_seed") / "summary.json").string();
  RunSummary s = run("C-1 near", "C-1", "near", 42, "success", "", 10);
  write_summary_json(path, s);
  std::stringstream text;
  text << std::ifstream(path).rdbuf();
  EXPECT_EQ(text.str().find("build_seed"), std::string::npos) << "absent: the nominal robot";
  EXPECT_FALSE(read_summary_json(path).build_seed.has_value());
  s.build_seed = 7;
  write_summary_json(path, s);
  EXPECT_EQ(read_summary_json(path).build_seed, std::optional<std::uint64_t>(7));
}

TEST(Results, CalibrationErrorIsWrittenOnlyWhenMeasuredAndRoundTrips) {
  const std::string path = (fresh_dir("calibration_error") / "summary.json").string();
  RunSummary s = run("C-1 near", "C-1", "near", 42, "success", "", 10);
  write_summary_json(path, s);
  EXPECT_FALSE(read_summary_json(path).calibration_error.has_value());
  CalibrationError e;
  e.given = "calibration";
  e.camera_mount_deg = 0.4;
  e.camera_mount_mm = 0.18;
  e.joint_offset_deg = {-1.4, 0.0001, 0.37};
  e.joint_offset_max_deg = 1.4;
  e.connection_max_mm = 0.6;
  e.fx_px = -0.06;
  e.k1 = -0.0015;
  e.intrinsics_max_px = 0.15;
  s.calibration_error = e;
  s.calibration_file = "cal5.yaml";
  write_summary_json(path, s);
  const RunSummary r = read_summary_json(path);
  ASSERT_TRUE(r.calibration_error.has_value());
  EXPECT_EQ(r.calibration_error->given, "calibration");
  EXPECT_DOUBLE_EQ(r.calibration_error->camera_mount_deg, 0.4);
  EXPECT_DOUBLE_EQ(r.calibration_error->camera_mount_mm, 0.18);
  EXPECT_EQ(r.calibration_error->joint_offset_deg, e.joint_offset_deg);
  EXPECT_DOUBLE_EQ(r.calibration_error->joint_offset_max_deg, 1.4);
  EXPECT_DOUBLE_EQ(r.calibration_error->connection_max_mm, 0.6);
  EXPECT_DOUBLE_EQ(r.calibration_error->fx_px, -0.06);
  EXPECT_DOUBLE_EQ(r.calibration_error->k1, -0.0015);
  EXPECT_DOUBLE_EQ(r.calibration_error->intrinsics_max_px, 0.15);
  EXPECT_EQ(r.calibration_file, "cal5.yaml");
}

TEST(Results, CsvStartsWithTheContractColumns) {
  EXPECT_EQ(results_csv_header().rfind(
                "scenario,category,seed,status,failure_reason,sim_time_s,wall_time_s,docked,lifted,"
                "dock_error_mm,dock_error_deg",
                0),
            0u);
  const std::string row = results_csv_row(run("C-1 near", "C-1", "near", 3, "success", "", 10));
  EXPECT_EQ(row.rfind("C-1 near,C-1,3,success,,13.000,", 0), 0u) << row;
  EXPECT_EQ(csv_field("a,b"), "\"a,b\"");
  EXPECT_EQ(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
}

TEST(Results, TableOneGroupsByScenarioInOrder) {
  std::vector<RunSummary> runs = {
      run("C-1 near", "C-1", "near", 1, "success", "", 10),
      run("C-1 near", "C-1", "near", 2, "success", "", 20),
      run("C-2 left", "C-2", "left", 1, "failure", "dock_miss", -1),
      run("C-1 near", "C-1", "near", 3, "failure", "target_lost", -1),
      run("C-2 left", "C-2", "left", 2, "error", "crashed", -1),
  };
  const auto rows = table_rows(runs);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].setting, "near");
  EXPECT_EQ(rows[0].runs, 3);
  EXPECT_EQ(rows[0].successes, 2);
  EXPECT_DOUBLE_EQ(rows[0].mean_time_to_dock_s, 15.0);
  ASSERT_EQ(rows[0].failures.size(), 1u);
  EXPECT_EQ(rows[0].failures[0].first, "target_lost");
  EXPECT_EQ(rows[1].successes, 0);
  EXPECT_EQ(rows[1].mean_time_to_dock_s, -1);
  const std::string md = summary_markdown("Table I", "dock6d batch x", runs);
  EXPECT_NE(md.find("| C-1 | near | 3 | 2 | 66.7 | 15.0 | target_lost 1 |"), std::string::npos)
      << md;
  EXPECT_NE(md.find("| C-2 | left | 2 | 0 | 0.0 | - | dock_miss 1, error: crashed 1 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| **all** | | 5 | 2 | 40.0 |"), std::string::npos) << md;
}

TEST(Results, TableOneHasDockErrorMedianAndMax) {
  std::vector<RunSummary> runs;
  for (double mm : {1.0, 3.0, 2.0}) {
    RunSummary r = run("C-1 near", "C-1", "near", runs.size() + 1, "success", "", 10);
    r.dock_error_mm = mm;
    r.dock_error_deg = mm / 10;
    runs.push_back(r);
  }
  RunSummary miss = run("C-1 near", "C-1", "near", 9, "failure", "dock_miss", -1);
  miss.dock_error_mm = 40;  // the closest approach of a run that never latched: not counted
  miss.dock_error_deg = 9;
  runs.push_back(miss);
  runs.push_back(run("C-2 left", "C-2", "left", 1, "failure", "timeout", -1));
  const auto rows = table_rows(runs);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_DOUBLE_EQ(rows[0].median_dock_error_mm, 2.0);
  EXPECT_DOUBLE_EQ(rows[0].max_dock_error_mm, 3.0);
  EXPECT_DOUBLE_EQ(rows[0].max_dock_error_deg, 0.3);
  EXPECT_EQ(rows[1].median_dock_error_mm, -1);
  const std::string md = summary_markdown("Table I", "", runs);
  EXPECT_NE(md.find("Dock error median / max (mm) | Dock error median / max (deg) |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| dock_miss 1 | 2.00 / 3.00 | 0.20 / 0.30 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| timeout 1 | - | - |"), std::string::npos) << md;
}

TEST(Results, ProvenanceRoundTripsAndHeadsSummaryMd) {
  RunSummary s = run("C-1 near", "C-1", "near", 100001, "success", "", 10);
  s.mission_file = "missions/dock.yaml";
  s.tree_hash = "0123456789abcdef";
  s.world_file = "missions/worlds/default.yaml";
  s.scenario_file = "missions/scenarios/table1.yaml";
  s.noise = "hardware_like";
  s.noise_terms = {{"encoder_noise_deg", 0.15}, {"pixel_noise_sigma", 0.0}};
  s.faults_file = "";
  s.calibration_file = "cal.yaml";
  s.dock6d_version = "0.1";
  s.git_commit = "abcdef012345";
  s.build_type = "Release";
  s.video_codec = "avc1";
  const auto path = std::filesystem::temp_directory_path() / "dock6d_results_provenance.json";
  write_summary_json(path.string(), s);
  const RunSummary r = read_summary_json(path.string());
  EXPECT_EQ(r.mission_file, s.mission_file);
  EXPECT_EQ(r.tree_hash, s.tree_hash);
  EXPECT_EQ(r.world_file, s.world_file);
  EXPECT_EQ(r.scenario_file, s.scenario_file);
  EXPECT_EQ(r.noise, "hardware_like");
  EXPECT_EQ(r.noise_terms, s.noise_terms);
  EXPECT_EQ(r.calibration_file, "cal.yaml");
  EXPECT_EQ(r.git_commit, "abcdef012345");
  EXPECT_EQ(r.build_type, "Release");
  EXPECT_EQ(r.video_codec, "avc1");
  // results.csv: the new columns after the contract's and the old extensions.
  EXPECT_NE(results_csv_header().find(",drawn_from,mission_file,tree_hash,world_file,scenario_file,"
                                      "noise,faults_file,calibration_file,dock6d_version,git_"
                                      "commit,build_type"),
            std::string::npos);
  const std::string row = results_csv_row(s);
  EXPECT_NE(row.find(",missions/dock.yaml,0123456789abcdef,missions/worlds/default.yaml,"
                     "missions/scenarios/table1.yaml,hardware_like,,cal.yaml,0.1,abcdef012345,"
                     "Release"),
            std::string::npos)
      << row;
  RunSummary other = s;
  other.seed = 100002;
  other.git_commit = "fedcba987654";
  const std::string md = summary_markdown("Table I", "dock6d batch x", {s, other});
  EXPECT_NE(md.find("- Mission: `missions/dock.yaml`\n"), std::string::npos) << md;
  EXPECT_NE(md.find("- Noise: `hardware_like (encoder_noise_deg 0.15)`\n"), std::string::npos)
      << md;
  EXPECT_NE(md.find("- Faults: `none`\n"), std::string::npos) << md;
  EXPECT_NE(md.find("- dock6d: varies: `0.1, commit abcdef012345, Release build`; `0.1, commit "
                    "fedcba987654, Release build`"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("- Seeds: C-1 near 100001..100002\n"), std::string::npos) << md;
}

TEST(Results, TelemetryHasHeaderAndInfiniteBlobError) {
  const auto path = std::filesystem::temp_directory_path() / "dock6d_telemetry_test.csv";
  TelemetryWriter w;
  ASSERT_TRUE(w.open(path.string(), 3));
  w.row(0.5, 0.1, 12.0, Eigen::Vector2d(0.25, -0.5), std::numeric_limits<double>::infinity(),
        Eigen::Vector3d(0.0034, -0.0012, 0.0675));
  w.close();
  std::ifstream in(path);
  std::string header, line;
  std::getline(in, header);
  std::getline(in, line);
  EXPECT_EQ(header,
            "t_s,rig_angle_rad,wheel_speed_rad_s,q0_rad,q1_rad,q2_rad,blob_error_px,dock_offset_x_"
            "mm,dock_offset_y_mm,"
            "dock_offset_z_mm");
  EXPECT_EQ(line, "0.5000,0.100000,12.0000,0.25000,-0.50000,,inf,3.40,-1.20,67.50");
}

}  // namespace
}  // namespace dock6d::tools
