// Loading module and chain descriptions: the defaults load and are
// consistent; malformed files are ModelErrors at the right file:line:column.
#include "world/model/chain_io.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>

namespace m = dock6d::world::model;

namespace {

TEST(ChainIo, DefaultModuleLoads) {
  const m::ModuleSpec mod = m::load_module(m::default_data_path("superbot_module.yaml"));
  EXPECT_EQ(mod.name, "superbot");
  ASSERT_EQ(mod.dof(), 3);
  ASSERT_EQ(mod.links.size(), 4u);
  EXPECT_EQ(mod.joints[0].kind, m::JointKind::kPitch);
  EXPECT_EQ(mod.joints[1].kind, m::JointKind::kRoll);
  EXPECT_NEAR(mod.joints[0].lower_rad, -M_PI / 2, 1e-12);
  EXPECT_NEAR(mod.joints[1].upper_rad, M_PI, 1e-12);
  double mass = 0;
  for (const auto& l : mod.links) mass += l.mass_kg;
  EXPECT_NEAR(mass, 0.5, 1e-9);
  // Total length dock A face to dock B face is 168 mm along the long axis.
  m::Pose p = Eigen::Isometry3d::Identity();
  for (const auto& j : mod.joints) p = p * j.origin;
  p = p * mod.dock_b;
  EXPECT_NEAR(p.translation().norm(), 0.168, 1e-12);
  // dock B's normal points away from dock A (opposite to dock A's normal).
  EXPECT_NEAR(p.linear().col(2).z(), -1.0, 1e-12);
}

TEST(ChainIo, DefaultArmIsSixDof) {
  const m::Chain arm = m::load_chain(m::default_data_path("arm_2modules.yaml"));
  EXPECT_EQ(arm.name, "arm_2modules");
  EXPECT_EQ(arm.dof(), 6);
  ASSERT_EQ(arm.modules.size(), 2u);
  EXPECT_EQ(arm.modules[0].name, "m1");
  EXPECT_EQ(arm.modules[1].name, "m2");
  std::string why;
  EXPECT_TRUE(arm.is_valid(&why)) << why;
  EXPECT_TRUE(arm.connections[1].isApprox(m::mated_connection(0)));
}

TEST(ChainIo, AppendGivesLongerValidChain) {
  m::Chain arm = m::load_chain(m::default_data_path("arm_2modules.yaml"));
  const m::ModuleSpec mod = m::load_module(m::default_data_path("superbot_module.yaml"));
  arm.append(mod, m::mated_connection(M_PI / 2));
  EXPECT_EQ(arm.dof(), 9);
  EXPECT_EQ(arm.connections.size(), 3u);
  std::string why;
  EXPECT_TRUE(arm.is_valid(&why)) << why;
  m::ModuleSpec broken = mod;
  broken.links.pop_back();
  EXPECT_THROW(arm.append(broken), std::invalid_argument);
  EXPECT_EQ(arm.dof(), 9);  // unchanged
}

// The ModelError that `load` throws (std::nullopt when it throws none).
template <class Load>
std::optional<m::ModelError> model_error(Load load) {
  try {
    load();
  } catch (const m::ModelError& e) {
    return e;
  }
  return std::nullopt;
}

// A module file with one line replaced must fail at that line.
struct BadModuleCase {
  const char* name;
  const char* yaml;
  const char* at;  // the error is at the first occurrence of this text
  const char* contains;
};

// 1-based line and column of the first occurrence of `at` in `text`.
std::pair<int, int> position_of(const std::string& text, const std::string& at) {
  const size_t pos = text.find(at);
  EXPECT_NE(pos, std::string::npos) << at;
  int line = 1, column = 1;
  for (size_t i = 0; i < pos; ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return {line, column};
}

const char* kGoodJoint =
    "    - {name: j, kind: pitch, origin: {}, axis: [1, 0, 0], limits_deg: [-90, 90],"
    " max_speed_rad_s: 1, max_torque_nm: 1}\n";

std::string module_with(const std::string& joint_line, const std::string& extra = "") {
  return std::string("module:\n  name: x\n  joints:\n") + joint_line +
         "  links:\n    - {name: a, box_size_m: [1, 1, 1], mass_kg: 1}\n"
         "    - {name: b, box_size_m: [1, 1, 1], mass_kg: 1}\n"
         "  dock_b: {}\n" +
         extra;
}

// `text` with the first `from` in it replaced by `to` (these build the
// cases before any test runs: a `from` not in it stops the test program).
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const size_t pos = text.find(from);
  if (pos == std::string::npos) throw std::invalid_argument("no '" + from + "' in the text");
  return text.replace(pos, from.size(), to);
}

class BadModule : public ::testing::TestWithParam<BadModuleCase> {};

TEST_P(BadModule, ErrorHasFileLineColumn) {
  const BadModuleCase& c = GetParam();
  const auto [line, column] = position_of(c.yaml, c.at);
  const auto e = model_error([&] { m::parse_module(c.yaml, "bad.yaml"); });
  ASSERT_TRUE(e) << "no error for " << c.name;
  EXPECT_EQ(e->file(), "bad.yaml");
  EXPECT_EQ(e->line(), line) << e->what();
  EXPECT_EQ(e->column(), column) << e->what();
  EXPECT_NE(std::string(e->what()).find(c.contains), std::string::npos) << e->what();
  EXPECT_EQ(std::string(e->what()).rfind(
                "bad.yaml:" + std::to_string(line) + ":" + std::to_string(column) + ": ", 0),
            0u)
      << e->what();
}

const std::string kUnknownKey = module_with(kGoodJoint, "  colour: red\n");
const std::string kBadKind = module_with(replaced(kGoodJoint, "kind: pitch", "kind: yaw"));
const std::string kBadNumber = module_with(replaced(kGoodJoint, "[-90, 90]", "[-90, ninety]"));
const std::string kZeroAxis = module_with(replaced(kGoodJoint, "[1, 0, 0]", "[0, 0, 0]"));
const std::string kSwappedLimits = module_with(replaced(kGoodJoint, "[-90, 90]", "[90, -90]"));
const std::string kMissingSpeed = module_with(replaced(kGoodJoint, " max_speed_rad_s: 1,", ""));
const std::string kNegativeSpeed =
    module_with(replaced(kGoodJoint, "max_speed_rad_s: 1", "max_speed_rad_s: -1"));
const std::string kShortAxis = module_with(replaced(kGoodJoint, "[1, 0, 0]", "[1, 0]"));
const std::string kTwoJointsTwoLinks = module_with(std::string(kGoodJoint) + kGoodJoint);
const std::string kBadPoseKey =
    module_with(replaced(kGoodJoint, "origin: {}", "origin: {xyz: [0, 0, 0]}"));
const std::string kBadInertia =
    replaced(module_with(kGoodJoint), "mass_kg: 1}", "mass_kg: 1, inertia_kgm2: [1, 1, 5]}");

INSTANTIATE_TEST_SUITE_P(
    Table, BadModule,
    ::testing::Values(
        BadModuleCase{"syntax", "module:\n  name: x\n  - y\n", "- y", "YAML syntax error"},
        BadModuleCase{"not_a_mapping", "- 1\n- 2\n", "- 1", "expected top-level key 'module'"},
        BadModuleCase{"wrong_top_key", "modul: {}\n", "modul", "unknown key 'modul'"},
        BadModuleCase{"missing_joints", "module:\n  name: x\n  links: []\n  dock_b: {}\n", "name",
                      "missing key 'joints'"},
        BadModuleCase{"unknown_key", kUnknownKey.c_str(), "colour", "unknown key 'colour'"},
        BadModuleCase{"bad_kind", kBadKind.c_str(), "yaw", "expected pitch or roll"},
        BadModuleCase{"bad_number", kBadNumber.c_str(), "ninety", "expected a number"},
        BadModuleCase{"zero_axis", kZeroAxis.c_str(), "[0, 0, 0]", "axis is zero"},
        BadModuleCase{"swapped_limits", kSwappedLimits.c_str(), "[90, -90]",
                      "expected lower < upper"},
        BadModuleCase{"missing_speed", kMissingSpeed.c_str(), "{name: j",
                      "missing key 'max_speed_rad_s'"},
        BadModuleCase{"negative_speed", kNegativeSpeed.c_str(), "-1", "expected a positive"},
        BadModuleCase{"short_axis", kShortAxis.c_str(), "[1, 0]", "expected a list of 3 numbers"},
        BadModuleCase{"link_count", kTwoJointsTwoLinks.c_str(), "- {name: a", "expected 3"},
        BadModuleCase{"bad_pose_key", kBadPoseKey.c_str(), "xyz:", "unknown key 'xyz'"},
        BadModuleCase{"bad_inertia", kBadInertia.c_str(), "[1, 1, 5]", "not a physical inertia"}),
    [](const auto& info) { return std::string(info.param.name); });

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

// A chain of the one module file `module` (its name on line 4, column 16).
std::string chain_of(const std::string& module) {
  return "chain:\n  base_mount: {}\n  modules:\n    - {module: " + module +
         "}\n  camera_in_end_dock: {}\n";
}

TEST(ChainIo, MissingModuleFileIsErrorAtItsName) {
  const std::string path = write_temp("chain_missing.yaml", chain_of("nowhere.yaml"));
  const auto e = model_error([&] { m::load_chain(path); });
  ASSERT_TRUE(e);
  EXPECT_EQ(e->file(), path);
  EXPECT_EQ(e->line(), 4);
  EXPECT_EQ(e->column(), 16);
  EXPECT_NE(e->message().find("cannot open module file 'nowhere.yaml'"), std::string::npos);
}

TEST(ChainIo, ErrorInReferencedModuleNamesThatFile) {
  const std::string mod = write_temp("bad_module.yaml", module_with(kGoodJoint, "  oops: 1\n"));
  const std::string chain = write_temp("chain_bad_module.yaml", chain_of("bad_module.yaml"));
  const auto e = model_error([&] { m::load_chain(chain); });
  ASSERT_TRUE(e);
  EXPECT_EQ(e->file(), mod);
  EXPECT_EQ(e->line(), 9);
}

TEST(ChainIo, ChainErrors) {
  const std::string base = m::default_data_dir();
  struct Case {
    std::string yaml;
    int line;
    const char* contains;
  };
  const std::vector<Case> cases = {
      {"chain:\n  base_mount: {}\n  modules: []\n  camera_in_end_dock: {}\n", 3, "non-empty"},
      {"chain:\n  base_mount: {}\n  modules:\n    - {module: superbot_module.yaml, turn_deg: 90}\n"
       "  camera_in_end_dock: {}\n",
       4, "first module has no connection"},
      {"chain:\n  base_mount: {}\n  modules:\n    - {module: superbot_module.yaml}\n"
       "    - {module: superbot_module.yaml, turn_deg: 90, connection: {}}\n"
       "  camera_in_end_dock: {}\n",
       5, "both connection and turn_deg"},
      {"chain:\n  base_mount: {}\n  modules:\n    - {module: superbot_module.yaml}\n", 2,
       "missing key 'camera_in_end_dock'"},
      {"chain:\n  base_mount: {rpy_deg: [0, 0, x]}\n  modules:\n    - {module: 3}\n"
       "  camera_in_end_dock: {}\n",
       2, "expected a number"},
      {"chain:\n  base_mount: {}\n  modules:\n    - {module: [1]}\n  camera_in_end_dock: {}\n", 4,
       "file name or a module description"},
  };
  for (const auto& c : cases) {
    const auto e = model_error([&] { m::parse_chain(c.yaml, "c.yaml", base); });
    if (!e) {
      ADD_FAILURE() << "no error for:\n" << c.yaml;
      continue;
    }
    EXPECT_EQ(e->line(), c.line) << e->what();
    EXPECT_NE(std::string(e->what()).find(c.contains), std::string::npos) << e->what();
  }
}

TEST(ChainIo, InlineModuleAndRename) {
  const std::string yaml =
      "chain:\n  base_mount: {}\n  modules:\n    - name: only\n      module:\n" +
      [] {
        std::string s = module_with(kGoodJoint);
        s = s.substr(s.find('\n') + 1);  // drop "module:"
        std::string out;
        size_t pos = 0;
        while (pos < s.size()) {
          size_t e = s.find('\n', pos);
          out += "      " + s.substr(pos, e - pos + 1);
          pos = e + 1;
        }
        return out;
      }() +
      "  camera_in_end_dock: {}\n";
  const m::Chain c = m::parse_chain(yaml, "inline.yaml", ".");
  ASSERT_EQ(c.modules.size(), 1u);
  EXPECT_EQ(c.modules[0].name, "only");
  EXPECT_EQ(c.dof(), 1);
  // Inertia defaults to a solid box: m/12 (1 + 1).
  EXPECT_NEAR(c.modules[0].links[0].inertia(0, 0), 2.0 / 12.0, 1e-12);
}

TEST(ChainIo, TyposAreNamedWithTheKeyMeant) {
  const auto pose_key = model_error([&] { m::parse_module(kBadPoseKey, "bad.yaml"); });
  ASSERT_TRUE(pose_key);
  EXPECT_NE(
      pose_key->message().find("unknown key 'xyz' in module.joints[0].origin (expected one of: "
                               "xyz_m, rpy_deg; did you mean 'xyz_m'?)"),
      std::string::npos)
      << pose_key->what();
  const auto speed = model_error([&] { m::parse_module(kNegativeSpeed, "bad.yaml"); });
  ASSERT_TRUE(speed);
  EXPECT_NE(speed->message().find("'module.joints[0].max_speed_rad_s' is -1 rad/s (expected a "
                                  "positive number (rad/s))"),
            std::string::npos)
      << "the range names the key's unit: " << speed->what();
}

// Angles in _deg keys come out in radians, as x * pi / 180 exactly.
TEST(ChainIo, DegreeKeysAreReadIntoRadians) {
  const m::ModuleSpec mod = m::parse_module(
      module_with("    - {name: j, kind: roll, origin: {}, axis: [0, 0, 2], limits_deg: [-81.3, "
                  "45], max_speed_rad_s: 1, max_torque_nm: 1}\n"),
      "deg.yaml");
  EXPECT_EQ(mod.joints[0].lower_rad, -81.3 * (M_PI / 180.0));
  EXPECT_EQ(mod.joints[0].upper_rad, 45 * (M_PI / 180.0));
  EXPECT_EQ(mod.joints[0].kind, m::JointKind::kRoll);
  EXPECT_EQ(mod.joints[0].axis, Eigen::Vector3d(0, 0, 1));
}

}  // namespace
