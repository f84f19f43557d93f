// The world file loader (issue 4): defaults, noise profiles, scenario
// overrides, and file:line:column errors for bad data.
#include "world/sim/world_options.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/support/what_thrown.hpp"

namespace dock6d::world::sim {
namespace {

const std::string kDefault = std::string(DOCK6D_SOURCE_DIR) + "/missions/worlds/default.yaml";

std::string write_world(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "dock6d_world_options_test";
  std::filesystem::create_directories(dir);
  const auto path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

std::string error_of(const std::string& path) {
  return testing::what_thrown<WorldFileError>([&] { load_world_options(path); });
}

TEST(WorldOptions, DefaultFileLoadsTheApparatus) {
  const WorldOptions w = load_world_options(kDefault);
  EXPECT_DOUBLE_EQ(w.bar.half_length_m, 0.5);
  EXPECT_DOUBLE_EQ(w.physics.step_s, 0.001);
  EXPECT_EQ(w.arm.chain.dof(), 6);
  EXPECT_EQ(w.target_module.module.dof(), 3);
  EXPECT_EQ(w.camera.width_px, 640);
  EXPECT_DOUBLE_EQ(w.camera.fps, 15);
  EXPECT_EQ(w.noise.name, "ideal");
  ASSERT_TRUE(w.noise_profiles.count("hardware_like"));
  EXPECT_GT(w.noise_profiles.at("hardware_like").backlash_deg, 0);
  const PinholeModel k = pinhole(w.camera);
  EXPECT_NEAR(2 * std::atan(320 / k.fx) * 180 / M_PI, 65, 1e-9);
  EXPECT_DOUBLE_EQ(k.cx, 319.5);
}

TEST(WorldOptions, UnknownKeyIsAnErrorWithItsPosition) {
  const auto path = write_world("typo.yaml", "pivot:\n  height_m: 0.5\n  static_frction_nm: 0.1\n");
  const std::string e = error_of(path);
  EXPECT_NE(e.find(path + ":3:3:"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key 'static_frction_nm'"), std::string::npos) << e;
  EXPECT_NE(e.find("(expected one of: height_m, static_friction_nm, kinetic_friction_nm, "
                   "viscous_nm_s, stick_speed_rad_s, valleys; did you mean "
                   "'static_friction_nm'?)"),
            std::string::npos)
      << "suggests the closest known key, then lists them: " << e;
}

TEST(WorldOptions, WrongTypesAndRangesSayWhatWasExpected) {
  auto e = error_of(write_world("type.yaml", "bar:\n  mass_kg: heavy\n"));
  EXPECT_NE(e.find(":2:12: 'bar.mass_kg' is not a number: 'heavy' (expected a number)"),
            std::string::npos)
      << e;
  e = error_of(write_world("range.yaml", "camera:\n  fps: -3\n"));
  EXPECT_NE(e.find(":2:8: 'camera.fps' is -3 (expected a number in [0.1, 1000])"),
            std::string::npos)
      << e;
  e = error_of(write_world("unit.yaml", "table:\n  tilt_deg: 12\n"));
  EXPECT_NE(e.find(":2:13: 'table.tilt_deg' is 12 deg (expected a number in [-10, 10] (deg))"),
            std::string::npos)
      << "a range names the key's unit: " << e;
  e = error_of(write_world("vec.yaml", "target:\n  position_m: [1, 2]\n"));
  EXPECT_NE(e.find("'target.position_m' has 2 values (expected a list of 3 numbers)"),
            std::string::npos)
      << e;
  e = error_of(write_world("dup.yaml", "bar:\n  mass_kg: 1\n  mass_kg: 2\n"));
  EXPECT_NE(e.find(":3:3: duplicate key 'mass_kg' in bar"), std::string::npos) << e;
  e = error_of(write_world("stepper.yaml", "physics:\n  stepper: quikstep\n"));
  EXPECT_NE(e.find(":2:12: 'physics.stepper' is 'quikstep' (expected step or quickstep; did you "
                   "mean 'quickstep'?)"),
            std::string::npos)
      << e;
  e = error_of(write_world("syntax.yaml", "pivot: {height_m: [\n"));
  EXPECT_NE(e.find("syntax.yaml:"), std::string::npos) << e;
  e = error_of(write_world("friction.yaml",
                           "pivot:\n  static_friction_nm: 0.01\n  kinetic_friction_nm: 0.02\n"));
  EXPECT_NE(e.find("kinetic_friction_nm 0.02 exceeds static_friction_nm"), std::string::npos) << e;
  e = error_of(write_world("chain.yaml", "arm:\n  chain_file: no_such_chain.yaml\n"));
  EXPECT_NE(e.find("no_such_chain.yaml"), std::string::npos) << e;
  e = error_of("/no/such/world.yaml");
  EXPECT_NE(e.find("/no/such/world.yaml:1:1: cannot open"), std::string::npos) << e;
}

TEST(WorldOptions, NoiseProfilesByNameTermsOrMapping) {
  const WorldOptions w = load_world_options(kDefault);
  EXPECT_EQ(noise_profile(w, "ideal").pixel_noise_sigma, 0);
  EXPECT_GT(noise_profile(w, "hardware_like").pixel_noise_sigma, 0);
  // hardware_built: hardware_like plus the build errors of the world file.
  const NoiseProfile hb = noise_profile(w, "hardware_built");
  EXPECT_EQ(hb.pixel_noise_sigma, noise_profile(w, "hardware_like").pixel_noise_sigma);
  EXPECT_FALSE(noise_profile(w, "hardware_like").has_build_errors());
  EXPECT_EQ(hb.build_camera_mount_deg, 1.5);
  EXPECT_EQ(hb.build_camera_mount_m, 0.003);
  EXPECT_EQ(hb.build_joint_offset_deg, 1.0);
  EXPECT_EQ(hb.build_connection_m, 0.0005);
  EXPECT_EQ(hb.build_connection_deg, 0.5);
  EXPECT_EQ(hb.build_focal_relative, 0.02);
  EXPECT_EQ(hb.build_principal_point_px, 8.0);
  EXPECT_EQ(hb.build_k1_mean, -0.08);
  EXPECT_EQ(hb.build_k1_sigma, 0.04);
  EXPECT_EQ(w.build_seed, 1u);
  try {
    noise_profile(w, "noisy");
    ADD_FAILURE() << "expected an error";
  } catch (const WorldFileError& e) {
    EXPECT_NE(std::string(e.what()).find("expected one of: hardware_built, hardware_like, ideal"),
              std::string::npos)
        << e.what();
  }
  const NoiseProfile t = noise_with_terms(w, "hardware_like", {{"pixel_noise_sigma", 7}});
  EXPECT_EQ(t.pixel_noise_sigma, 7);
  EXPECT_EQ(t.backlash_deg, noise_profile(w, "hardware_like").backlash_deg);
  try {
    noise_with_terms(w, "ideal", {{"pixel_noize_sigma", 1}});
    ADD_FAILURE() << "expected an error";
  } catch (const WorldFileError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean 'pixel_noise_sigma'?"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(noise_with_terms(w, "ideal", {{"frame_drop_probability", 2}}), WorldFileError);

  const YAML::Node m = YAML::Load("{profile: hardware_like, blur_sigma_px: 2.5}");
  const NoiseProfile n = noise_from_yaml(w, m, "scenario.yaml");
  EXPECT_EQ(n.blur_sigma_px, 2.5);
  EXPECT_GT(n.encoder_noise_deg, 0);
  const YAML::Node bad = YAML::Load("{blur_sigma: 2.5}");
  EXPECT_THROW(noise_from_yaml(w, bad, "scenario.yaml"), WorldFileError);
  try {
    noise_from_yaml(w, YAML::Load("hardware_lik"), "scenario.yaml");
    ADD_FAILURE() << "expected an error";
  } catch (const WorldFileError& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "scenario.yaml:1:1: unknown noise profile 'hardware_lik' "
                  "(expected one of: hardware_built, hardware_like, ideal, or a mapping; "
                  "did you mean 'hardware_like'?)"),
              std::string::npos)
        << e.what();
  }
}

TEST(WorldOptions, CustomProfilesInTheFileAndScenarioTargets) {
  const auto path = write_world("profiles.yaml",
                                "noise_profiles:\n"
                                "  blurry: {base: hardware_like, blur_sigma_px: 3}\n"
                                "  drops: {frame_drop_probability: 0.5}\n"
                                "noise: blurry\n");
  const WorldOptions w = load_world_options(path);
  EXPECT_EQ(w.noise.name, "blurry");
  EXPECT_EQ(w.noise.blur_sigma_px, 3);
  EXPECT_GT(w.noise.backlash_deg, 0);
  EXPECT_EQ(noise_profile(w, "drops").frame_drop_probability, 0.5);
  EXPECT_EQ(noise_profile(w, "drops").backlash_deg, 0);

  const TargetPlacement t = target_from_yaml(
      YAML::Load(
          "{position_m: [0.6, 0.1, 0], rpy_deg: [0, 0, 30], on_wedge: true, wedge_angle_deg: 20}"),
      "s.yaml");
  EXPECT_TRUE(t.on_wedge);
  EXPECT_EQ(t.wedge_angle_deg, 20);
  EXPECT_EQ(t.position_m.x(), 0.6);
  EXPECT_EQ(t.rpy_deg.z(), 30);
  EXPECT_THROW(target_from_yaml(YAML::Load("{position: [0, 0, 0]}"), "s.yaml"), WorldFileError);
}

}  // namespace
}  // namespace dock6d::world::sim

namespace dock6d::world::sim {
namespace {

// Issue 20's second module: a `targets:` list of target modules, each with
// its own tag id and placement.
TEST(WorldOptions, TargetsListGivesTheFirstTargetAndTheOthers) {
  const auto path = write_world("two_targets.yaml",
                                "targets:\n"
                                "  - {tag_id: 3, position_m: [0.5, 0.0, 0.0]}\n"
                                "  - {tag_id: 7, position_m: [0.3, -0.4, 0.0], rpy_deg: [0, 0, "
                                "-45]}\n");
  const WorldOptions w = load_world_options(path);
  EXPECT_EQ(w.target_module.tag_id, 3);
  EXPECT_DOUBLE_EQ(w.target.position_m.x(), 0.5);
  ASSERT_EQ(w.more_targets.size(), 1u);
  EXPECT_EQ(w.more_targets[0].tag_id, 7);
  EXPECT_DOUBLE_EQ(w.more_targets[0].placement.position_m.y(), -0.4);
  EXPECT_DOUBLE_EQ(w.more_targets[0].placement.rpy_deg.z(), -45);
  EXPECT_FALSE(w.more_targets[0].placement.on_wedge);
  // The single-target keys are unchanged: no list, no more targets.
  EXPECT_TRUE(load_world_options(kDefault).more_targets.empty());
}

TEST(WorldOptions, BadTargetsListsAreErrorsAtTheirPlace) {
  const auto expect_error = [](const std::string& name, const std::string& text,
                               const std::string& where, const std::string& what) {
    const auto path = write_world(name, text);
    const std::string e = error_of(path);
    EXPECT_NE(e.find(path + ":" + where + ":"), std::string::npos) << e;
    EXPECT_NE(e.find(what), std::string::npos) << e;
  };
  expect_error("dup.yaml",
               "targets:\n"
               "  - {tag_id: 1, position_m: [0.5, 0.0, 0.0]}\n"
               "  - {tag_id: 1, position_m: [0.0, 0.5, 0.0]}\n",
               "3:14", "'targets[1].tag_id' 1 is also targets[0]'s");
  expect_error("overlap.yaml",
               "targets:\n"
               "  - {tag_id: 0, position_m: [0.5, 0.0, 0.0]}\n"
               "  - {tag_id: 1, position_m: [0.55, 0.0, 0.0]}\n",
               "3:29", "'targets[1]' overlaps targets[0]: their centres are 0.050 m apart");
  expect_error("empty.yaml", "targets: []\n", "1:10", "'targets' must be a non-empty list");
  expect_error("no_place.yaml", "targets:\n  - {tag_id: 0}\n", "2:5", "position_m");
  expect_error("bad_id.yaml", "targets:\n  - {tag_id: 600, position_m: [0.5, 0, 0]}\n", "2:14",
               "tag_id");
  expect_error("wedge.yaml",
               "targets:\n"
               "  - {tag_id: 0, position_m: [0.5, 0.0, 0.0]}\n"
               "  - {tag_id: 1, position_m: [0.0, 0.5, 0.0], on_wedge: true}\n",
               "3:56", "only the first target may stand on a wedge");
  expect_error("both.yaml",
               "target: {position_m: [0.5, 0, 0]}\n"
               "targets:\n  - {tag_id: 0, position_m: [0.5, 0, 0]}\n",
               "3:3", "'targets' and 'target' in one world file");
  expect_error("tag_twice.yaml",
               "target_module: {tag_id: 2}\n"
               "targets:\n  - {tag_id: 0, position_m: [0.5, 0, 0]}\n",
               "1:25", "'target_module.tag_id' and 'targets'");
}

TEST(WorldOptions, TheTwoTargetWorldLoads) {
  const WorldOptions w =
      load_world_options(std::string(DOCK6D_SOURCE_DIR) + "/missions/worlds/two_targets.yaml");
  EXPECT_EQ(w.target_module.tag_id, 0);
  ASSERT_EQ(w.more_targets.size(), 1u);
  EXPECT_EQ(w.more_targets[0].tag_id, 1);
  EXPECT_EQ(w.arm.chain.dof(), 6);
}

}  // namespace
}  // namespace dock6d::world::sim
