// `dock6d validate` tells a file's kind by its top-level keys and checks
// scenario, fault, world and calibration files with their own loaders (it
// used to read every file as a mission: a scenario file's keys were
// "unknown in a mission file").
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/tools/cli/cli_run.hpp"

namespace {

using dock6d::testing::dock6d_in;

const std::string kSrc = DOCK6D_SOURCE_DIR;

std::string write_temp(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "dock6d_validate_test";
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path.string();
}

TEST(Validate, KnowsEachDataFileByItsTopLevelKeys) {
  const auto r = dock6d_in(kSrc,
                           "validate missions/scenarios/table1.yaml missions/worlds/default.yaml "
                           "missions/faults/camera_blackout.yaml missions/dock.yaml");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("table1.yaml: ok (scenario file)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("default.yaml: ok (world file)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("camera_blackout.yaml: ok (fault file)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("dock.yaml: ok (mission 'dock'"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("in a mission file"), std::string::npos) << r.out;
}

TEST(Validate, ABadScenarioFileGetsTheScenarioLoadersErrors) {
  const auto f = write_temp("bad_scenario.yaml",
                            "scenarios:\n  - name: x\n    category: C-1\n    categry: C-2\n");
  const auto r = dock6d_in("", "validate " + f);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find(f + ":4:5: unknown key 'categry' in a scenario"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("did you mean 'category'?"), std::string::npos) << r.out;
}

TEST(Validate, ABadFaultAndWorldFileAreExitTwoWithTheirPositions) {
  const auto faults =
      write_temp("bad_faults.yaml", "faults:\n  - {type: camera_blackot, start_s: 1}\n");
  auto r = dock6d_in("", "validate " + faults);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find(faults + ":2:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("did you mean 'camera_blackout'?"), std::string::npos) << r.out;

  const auto world = write_temp("bad_world.yaml", "pivot:\n  static_friction_nm: -1\n");
  r = dock6d_in("", "validate " + world);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find(world + ":"), std::string::npos) << r.out;
}

}  // namespace
