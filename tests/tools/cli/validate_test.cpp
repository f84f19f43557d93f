// `dock6d validate` tells a file's kind by its top-level keys and checks
// scenario, fault, world and calibration files with their own loaders (it
// used to read every file as a mission: a scenario file's keys were
// "unknown in a mission file").
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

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

// A bad file of each kind is exit 2 with its loader's message: at its
// position (FILE is the file's path), with a did-you-mean where a name is
// misspelt. The codes a mission names in `on:` come from one registered
// list: a misspelt one names a recovery that could never run.
struct BadFile {
  std::string name;
  std::string text;
  std::vector<std::string> says;
};

const std::vector<BadFile> kBadFiles = {
    {"bad_scenario",
     "scenarios:\n  - name: x\n    category: C-1\n    categry: C-2\n",
     {"FILE:4:5: unknown key 'categry' in a scenario", "did you mean 'category'?"}},
    {"bad_faults",
     "faults:\n  - {type: camera_blackot, start_s: 1}\n",
     {"FILE:2:", "did you mean 'camera_blackout'?"}},
    {"bad_world", "pivot:\n  static_friction_nm: -1\n", {"FILE:"}},
    {"bad_code",
     "mission: t\ntree:\n  recover:\n    child: {dock: {path: \"{p}\"}}\n"
     "    on:\n      dock_mis: {stow: {}}\n"
     "blackboard: {p: 0}\n",
     {"FILE:6:7: unknown failure code 'dock_mis' in recovery", "did you mean 'dock_miss'?"}},
    {"bad_state_code",
     "mission: t\ntree:\n  state_machine:\n    initial: a\n    states:\n"
     "      a: {tree: {wait: {duration_s: 1}}, on: {target_lots: b}}\n"
     "      b: {tree: {wait: {duration_s: 1}}}\n",
     {"unknown failure code 'target_lots' in outcome of state 'a'", "did you mean 'target_lost'?"}},
};

class ValidateBadFile : public ::testing::TestWithParam<BadFile> {};

TEST_P(ValidateBadFile, IsExitTwoWithItsLoadersMessage) {
  const BadFile& b = GetParam();
  const std::string f = write_temp(b.name + ".yaml", b.text);
  const auto r = dock6d_in("", "validate " + f);
  EXPECT_EQ(r.code, 2) << r.out;
  for (std::string says : b.says) {
    if (says.starts_with("FILE")) says.replace(0, 4, f);
    EXPECT_NE(r.out.find(says), std::string::npos) << says << "\n" << r.out;
  }
}

INSTANTIATE_TEST_SUITE_P(Validate, ValidateBadFile, ::testing::ValuesIn(kBadFiles),
                         [](const ::testing::TestParamInfo<BadFile>& i) { return i.param.name; });

TEST(Validate, KnownCodesAndAFailNodesOwnCodeAreAccepted) {
  const auto f = write_temp("good_codes.yaml",
                            "mission: t\ntree:\n  recover:\n    child:\n      sequence:\n"
                            "        - fail: {code: my_own_code}\n"
                            "    on:\n      my_own_code: {wait: {duration_s: 0}}\n"
                            "      marker_not_found: {wait: {duration_s: 0}}\n"
                            "      safety_stop: {wait: {duration_s: 0}}\n"
                            "      module_dead: {wait: {duration_s: 0}}\n"
                            "      failure: {wait: {duration_s: 0}}\n");
  const auto r = dock6d_in("", "validate " + f);
  EXPECT_EQ(r.code, 0) << r.out;
}

}  // namespace
