// Scenario files: the DESIGN.md section 4 keys, extensions, selection,
// errors with file:line:column, and the seeded C-4 draw.
#include "app/scenario.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/support/what_thrown.hpp"

namespace dock6d::tools {
namespace {

const char* kTwoRows = R"(defaults:
  noise: hardware_like
  runs: 5
scenarios:
  - name: C-1 near
    category: C-1
    target: {position_m: [0.50, 0.00, 0.0], rpy_deg: [0, 0, 0]}
    rig_start_deg: 3.0
    noise: ideal
    runs: 10
    seed: 1
  - name: C-3 back
    category: C-3
    setting: back
    target: {position_m: [0.60, 0.00, 0.0], rpy_deg: [0, 25, 0]}
    on_wedge: true
    wedge_angle_deg: 25
    seed: 7
  - name: C-4
    category: C-4
    random_from: [C-1 near, C-3 back]
    random_rig_offset_deg: [90, 270]
    seed: 100
)";

std::string error_of(const std::string& text) {
  return testing::what_thrown<ScenarioError>([&] { parse_scenario_text(text, "s.yaml"); });
}

TEST(ScenarioFile, ReadsContractKeysAndExtensions) {
  const ScenarioFile f = parse_scenario_text(kTwoRows, "s.yaml");
  ASSERT_EQ(f.scenarios.size(), 3u);
  const Scenario& a = f.scenarios[0];
  EXPECT_EQ(a.name, "C-1 near");
  EXPECT_EQ(a.category, "C-1");
  EXPECT_EQ(a.setting, "near");  // derived from the name
  EXPECT_DOUBLE_EQ(a.target.position_m.x(), 0.5);
  EXPECT_DOUBLE_EQ(a.rig_start_deg, 3.0);
  EXPECT_EQ(a.noise.profile, "ideal");
  EXPECT_EQ(a.runs, 10);
  EXPECT_EQ(a.seed, 1u);
  EXPECT_FALSE(a.on_wedge);
  const Scenario& b = f.scenarios[1];
  EXPECT_EQ(b.setting, "back");
  EXPECT_EQ(b.noise.profile, "hardware_like");  // from defaults
  EXPECT_EQ(b.runs, 5);                         // from defaults
  EXPECT_TRUE(b.on_wedge);
  EXPECT_DOUBLE_EQ(b.target.rpy_deg.y(), 25.0);
  EXPECT_EQ(f.scenarios[2].setting, "*");
  EXPECT_EQ(f.scenarios[2].random_from.size(), 2u);
}

TEST(ScenarioFile, NoiseMappingKeepsProfileAndTerms) {
  const ScenarioFile f = parse_scenario_text(R"(scenarios:
  - name: x
    category: C-1
    noise: {profile: hardware_like, pixel_noise_sigma: 2.5}
)",
                                             "s.yaml");
  EXPECT_EQ(f.scenarios[0].noise.profile, "hardware_like");
  EXPECT_DOUBLE_EQ(f.scenarios[0].noise.terms.at("pixel_noise_sigma"), 2.5);
  // A term the world does not have is caught when the file loads, not at the run.
  const std::string e = error_of(
      "scenarios:\n  - name: x\n    category: C-1\n"
      "    noise: {profile: hardware_like, pixel_noise_sgima: 2.5}\n");
  EXPECT_EQ(
      e.rfind("s.yaml:4:37: unknown key 'pixel_noise_sgima' in noise (expected one of: profile, "
              "base, encoder_noise_deg,",
              0),
      0u)
      << e;
  EXPECT_NE(e.find("; did you mean 'pixel_noise_sigma'?)"), std::string::npos) << e;
}

TEST(ScenarioFile, SelectionByNameAndOnlyRow) {
  const ScenarioFile f = parse_scenario_text(kTwoRows, "s.yaml");
  EXPECT_EQ(select_scenario(f, "C-3 back").seed, 7u);
  EXPECT_THROW(select_scenario(f, ""), ScenarioError);
  try {
    select_scenario(f, "C-9");
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("no scenario named 'C-9'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("'C-1 near'"), std::string::npos);
  }
  const auto sel = parse_scenario_selection("missions/scenarios/table1.yaml#C-1 far");
  EXPECT_EQ(sel.path, "missions/scenarios/table1.yaml");
  EXPECT_EQ(sel.name, "C-1 far");
  const ScenarioFile one =
      parse_scenario_text("scenarios:\n  - {name: only, category: C-1}\n", "o.yaml");
  EXPECT_EQ(select_scenario(one, "").name, "only");
}

TEST(ScenarioFile, ErrorsCarryFileLineColumn) {
  EXPECT_EQ(error_of("scenarios:\n  - name: a\n    category: C-1\n    runs: zero\n"),
            "s.yaml:4:11: 'runs' is not a number: 'zero' (expected a number)");
  EXPECT_EQ(
      error_of("scenarios:\n  - name: a\n    category: C-1\n    target: {position_m: [1, 2]}\n"),
      "s.yaml:4:26: 'target.position_m' has 2 values (expected a list of 3 numbers)");
  const std::string unknown =
      error_of("scenarios:\n  - name: a\n    category: C-1\n    colour: red\n");
  EXPECT_EQ(unknown.rfind("s.yaml:4:5: unknown key 'colour' in a scenario (expected one of: name, "
                          "category,",
                          0),
            0u)
      << unknown;
  EXPECT_EQ(
      error_of("scenarios:\n  - name: a\n    category: C-1\n    rig_strat_deg: 3\n"),
      "s.yaml:4:5: unknown key 'rig_strat_deg' in a scenario (expected one of: name, category, "
      "setting, target, on_wedge, wedge_angle_deg, wedge_footprint_m, rig_start_deg, "
      "arm_start_deg, noise, runs, seed, time_limit_s, random_from, random_rig_offset_deg, jitter, "
      "targets; "
      "did you mean 'rig_start_deg'?)");
  EXPECT_EQ(error_of("scenarios:\n  - name: a\n    category: C-3\n    wedge_angle_deg: 60\n"),
            "s.yaml:4:22: 'wedge_angle_deg' is 60 deg (expected a number in [0, 60) (deg))");
  EXPECT_EQ(error_of("scenario:\n  - name: a\n"),
            "s.yaml:1:1: unknown key 'scenario' in the scenario file (expected one of: defaults, "
            "scenarios; did you mean 'scenarios'?)\n"
            "s.yaml:1:1: missing 'scenarios' (expected a list of scenarios)");
  EXPECT_EQ(error_of("scenarios: [\n"),
            error_of("scenarios: [\n"));  // stable
  EXPECT_EQ(error_of("scenarios: [\n").rfind("s.yaml:", 0), 0u);
  EXPECT_EQ(
      error_of("scenarios:\n  - name: a\n    category: C-1\n  - name: a\n    category: C-1\n"),
      "s.yaml:4:11: duplicate scenario name 'a' (expected unique names)");
  EXPECT_EQ(error_of("scenarios:\n  - name: r\n    category: C-4\n    random_from: [nope]\n")
                .rfind("s.yaml:4:18: random_from names unknown scenario 'nope'", 0),
            0u);
}

TEST(ScenarioFile, WedgeFootprintIsReadCarriedIntoDrawsAndChecked) {
  const ScenarioFile f = parse_scenario_text(R"(scenarios:
  - name: w
    category: C-3
    target: {position_m: [0.6, 0, 0]}
    on_wedge: true
    wedge_footprint_m: [0.10, 0.16]
  - name: r
    category: C-4
    random_from: [w]
)",
                                             "s.yaml");
  EXPECT_DOUBLE_EQ(f.scenarios[0].wedge_footprint_m.x(), 0.10);
  EXPECT_DOUBLE_EQ(f.scenarios[0].wedge_footprint_m.y(), 0.16);
  EXPECT_DOUBLE_EQ(resolve_scenario(f, f.scenarios[0], 1).wedge_footprint_m.x(), 0.10);
  // A random row takes the wedge of the row it drew from.
  EXPECT_DOUBLE_EQ(resolve_scenario(f, f.scenarios[1], 3).wedge_footprint_m.y(), 0.16);
  const std::string expected =
      "'wedge_footprint_m' must be two lengths [along the rise, across] in metres, each from 0.09 "
      "to 1 "
      "(expected e.g. wedge_footprint_m: [0.10, 0.16])";
  EXPECT_EQ(error_of("scenarios:\n  - name: a\n    category: C-3\n    wedge_footprint_m: [0.1]\n"),
            "s.yaml:4:24: " + expected);
  EXPECT_EQ(
      error_of("scenarios:\n  - name: a\n    category: C-3\n    wedge_footprint_m: [0.05, 0.2]\n"),
      "s.yaml:4:24: " + expected);
  EXPECT_EQ(
      error_of("scenarios:\n  - name: a\n    category: C-3\n    wedge_footprint_m: [x, 0.2]\n"),
      "s.yaml:4:24: " + expected);
}

TEST(ScenarioFile, EveryProblemIsReported) {
  const std::string e = error_of(
      "scenarios:\n  - name: a\n    category: C-1\n    runs: -1\n    seed: x\n    noise: [1]\n");
  int lines = 1;
  for (char c : e) lines += c == '\n';
  EXPECT_EQ(lines, 3) << e;
}

TEST(ScenarioFile, ARandomRowAfterAnEntryThatIsNoMappingIsChecked) {
  // Found by config_loader_fuzz: the random_from check looked rows up by
  // their list index, so after a skipped scalar entry it subscripted that
  // scalar and a YAML::BadSubscript escaped instead of a ScenarioError.
  const std::string text =
      "scenarios:\n  - just text\n  - name: C-4\n    category: C-4\n"
      "    random_from: [C-7 back]\n";
  const std::string e = error_of(text);
  EXPECT_NE(e.find("s.yaml:2:5: a scenario must be a mapping"), std::string::npos) << e;
  EXPECT_NE(e.find("s.yaml:5:18: random_from names unknown scenario 'C-7 back'"), std::string::npos)
      << e;
}

TEST(ScenarioFile, MissingFileIsAClearError) {
  EXPECT_THROW(load_scenario_file("/nonexistent/s.yaml"), ScenarioError);
}

TEST(ScenarioFile, RandomRowIsDeterministicPerSeedAndStaysOnTheCircle) {
  const ScenarioFile f = parse_scenario_text(kTwoRows, "s.yaml");
  const Scenario& c4 = f.scenarios[2];
  const ResolvedScenario a = resolve_scenario(f, c4, 100);
  const ResolvedScenario b = resolve_scenario(f, c4, 100);
  EXPECT_EQ(a.drawn_from, b.drawn_from);
  EXPECT_EQ(a.target.position_m, b.target.position_m);
  int differ = 0;
  bool saw_wedge = false, saw_flat = false;
  for (std::uint64_t seed = 100; seed < 140; ++seed) {
    const ResolvedScenario r = resolve_scenario(f, c4, seed);
    const Scenario* src = f.find(r.drawn_from);
    ASSERT_NE(src, nullptr);
    // Same distance from the pivot and the same height as the row it came from.
    EXPECT_NEAR(r.target.position_m.head<2>().norm(), src->target.position_m.head<2>().norm(),
                1e-12);
    EXPECT_DOUBLE_EQ(r.target.position_m.z(), src->target.position_m.z());
    EXPECT_EQ(r.on_wedge, src->on_wedge);
    (r.on_wedge ? saw_wedge : saw_flat) = true;
    // Far enough around the circle to need the search: the offset (90..270
    // deg) plus where the source row put the target relative to its arm.
    const double at = std::atan2(r.target.position_m.y(), r.target.position_m.x()) * 180 / M_PI;
    const double src_at =
        std::atan2(src->target.position_m.y(), src->target.position_m.x()) * 180 / M_PI;
    const double rel =
        std::fmod(at - c4.rig_start_deg - (src_at - src->rig_start_deg) + 720.0, 360.0);
    EXPECT_GE(rel, 90.0 - 1e-9);
    EXPECT_LE(rel, 270.0 + 1e-9);
    differ += r.target.position_m != a.target.position_m;
  }
  EXPECT_GT(differ, 30);
  EXPECT_TRUE(saw_wedge);
  EXPECT_TRUE(saw_flat);
  // A fixed row resolves to itself.
  const ResolvedScenario fixed = resolve_scenario(f, f.scenarios[1], 3);
  EXPECT_EQ(fixed.target.position_m, f.scenarios[1].target.position_m);
  EXPECT_TRUE(fixed.on_wedge);
  EXPECT_EQ(fixed.seed, 3u);
}

}  // namespace
}  // namespace dock6d::tools

namespace dock6d::tools {
namespace {

TEST(Table1File, HasThePapersNineRows) {
  const ScenarioFile f =
      load_scenario_file(std::string(DOCK6D_SOURCE_DIR) + "/missions/scenarios/table1.yaml");
  ASSERT_EQ(f.scenarios.size(), 9u);
  const std::vector<std::pair<std::string, std::string>> rows = {
      {"C-1", "near"},  {"C-1", "far"},  {"C-2", "left"},  {"C-2", "right"}, {"C-3", "back"},
      {"C-3", "front"}, {"C-3", "left"}, {"C-3", "right"}, {"C-4", "*"}};
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(f.scenarios[i].category, rows[i].first);
    EXPECT_EQ(f.scenarios[i].setting, rows[i].second);
    EXPECT_EQ(f.scenarios[i].arm_start_deg.size(), 6u);
  }
  for (int i = 4; i < 8; ++i) {
    EXPECT_TRUE(f.scenarios[i].on_wedge);
    EXPECT_DOUBLE_EQ(f.scenarios[i].wedge_angle_deg, 25.0);
  }
  EXPECT_FALSE(f.scenarios[8].random_from.empty());
  // A C-4 draw takes the search pose of the row it was drawn from.
  const ResolvedScenario a = resolve_scenario(f, f.scenarios[8], 9001);
  EXPECT_EQ(a.arm_start_deg, f.find(a.drawn_from)->arm_start_deg);
}

}  // namespace
}  // namespace dock6d::tools

namespace dock6d::tools {
namespace {

// A row with its own jitter (yaw only); kJittered has it among rows that
// take the defaults.
const std::string kC3Right = R"(  - name: C-3 right
    category: C-3
    target: {position_m: [0.50, 0.071, 0.0], rpy_deg: [0, 0, 90]}
    on_wedge: true
    jitter: {yaw_deg: 3}
    seed: 7
)";

const std::string kJittered = R"(defaults:
  jitter: {position_m: 0.02, yaw_deg: 6, rig_start_deg: 2}
scenarios:
  - name: C-1 near
    category: C-1
    target: {position_m: [0.50, 0.00, 0.0], rpy_deg: [0, 0, 90]}
    rig_start_deg: 3.0
    seed: 1
)" + kC3Right + R"(  - name: C-4
    category: C-4
    random_from: [C-1 near, C-3 right]
    seed: 100
)";

TEST(ScenarioJitter, ReadsHalfWidthsFromRowOrDefaults) {
  const ScenarioFile f = parse_scenario_text(kJittered, "s.yaml");
  EXPECT_DOUBLE_EQ(f.scenarios[0].jitter.position_m, 0.02);
  EXPECT_DOUBLE_EQ(f.scenarios[0].jitter.yaw_deg, 6.0);
  EXPECT_DOUBLE_EQ(f.scenarios[0].jitter.rig_start_deg, 2.0);
  // A row's own mapping replaces the defaults' (keys it leaves out keep theirs).
  EXPECT_DOUBLE_EQ(f.scenarios[1].jitter.yaw_deg, 3.0);
  EXPECT_DOUBLE_EQ(f.scenarios[1].jitter.position_m, 0.02);
  EXPECT_TRUE(f.scenarios[2].jitter.any());
  EXPECT_FALSE(parse_scenario_text(kTwoRows, "s.yaml").scenarios[0].jitter.any());
}

TEST(ScenarioJitter, BadValuesNameTheKeyAndPlace) {
  const std::string head = "scenarios:\n  - name: a\n    category: C-1\n";
  const std::string neg = error_of(head + "    jitter: {position_m: -0.01}\n");
  EXPECT_NE(neg.find("s.yaml:4:"), std::string::npos) << neg;
  EXPECT_NE(neg.find("position_m"), std::string::npos) << neg;
  const std::string unknown = error_of(head + "    jitter: {pos_m: 0.01}\n");
  EXPECT_NE(unknown.find("s.yaml:4:"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("pos_m"), std::string::npos) << unknown;
  const std::string scalar = error_of(head + "    jitter: 0.01\n");
  EXPECT_NE(scalar.find("s.yaml:4:13: 'jitter' must be a mapping"), std::string::npos) << scalar;
  const std::string huge = error_of(head + "    jitter: {yaw_deg: 120}\n");
  EXPECT_NE(huge.find("yaw_deg"), std::string::npos) << huge;
}

TEST(ScenarioJitter, DrawsWithinBoundsPerSeedAndRepeatsForASeed) {
  const ScenarioFile f = parse_scenario_text(kJittered, "s.yaml");
  const Scenario& s = f.scenarios[0];
  double max_dx = 0, max_dyaw = 0, max_drig = 0;
  int moved = 0;
  for (std::uint64_t seed = 20001; seed < 20201; ++seed) {
    const ResolvedScenario r = resolve_scenario(f, s, seed);
    EXPECT_EQ(r.seed, seed);  // the world's noise seed is untouched
    const Eigen::Vector3d d = r.target.position_m - s.target.position_m;
    EXPECT_LE(std::abs(d.x()), 0.02);
    EXPECT_LE(std::abs(d.y()), 0.02);
    EXPECT_DOUBLE_EQ(d.z(), 0.0);
    EXPECT_DOUBLE_EQ(r.target.rpy_deg.x(), 0.0);
    EXPECT_DOUBLE_EQ(r.target.rpy_deg.y(), 0.0);
    const double dyaw = r.target.rpy_deg.z() - 90.0;
    const double drig = r.rig_start_deg - 3.0;
    EXPECT_LE(std::abs(dyaw), 6.0);
    EXPECT_LE(std::abs(drig), 2.0);
    max_dx = std::max(max_dx, std::abs(d.x()));
    max_dyaw = std::max(max_dyaw, std::abs(dyaw));
    max_drig = std::max(max_drig, std::abs(drig));
    if (d.head<2>().norm() > 1e-4) ++moved;
    const ResolvedScenario again = resolve_scenario(f, s, seed);
    EXPECT_EQ(again.target.position_m, r.target.position_m);
    EXPECT_EQ(again.target.rpy_deg, r.target.rpy_deg);
    EXPECT_EQ(again.rig_start_deg, r.rig_start_deg);
  }
  // The draws fill their ranges: a Monte Carlo over placements, not a replay.
  EXPECT_GT(max_dx, 0.018);
  EXPECT_GT(max_dyaw, 5.4);
  EXPECT_GT(max_drig, 1.8);
  EXPECT_GT(moved, 195);
  // Seeds next to each other give unrelated placements.
  EXPECT_NE(resolve_scenario(f, s, 20001).target.position_m,
            resolve_scenario(f, s, 20002).target.position_m);
}

TEST(ScenarioJitter, OnlyTheNamedTermsMove) {
  const ScenarioFile f = parse_scenario_text(kJittered, "s.yaml");
  const ScenarioFile only_yaw = parse_scenario_text("scenarios:\n" + kC3Right, "s.yaml");
  const ResolvedScenario r = resolve_scenario(only_yaw, only_yaw.scenarios[0], 20005);
  EXPECT_EQ(r.target.position_m, only_yaw.scenarios[0].target.position_m);
  EXPECT_EQ(r.rig_start_deg, only_yaw.scenarios[0].rig_start_deg);
  EXPECT_NE(r.target.rpy_deg.z(), 90.0);
  EXPECT_TRUE(r.on_wedge);  // the wedge turns with the target (same yaw)
  // The yaw draw is the same whatever the other magnitudes: draws are made in
  // a fixed order from one stream, scaled by their own half-width.
  const ResolvedScenario all = resolve_scenario(f, f.scenarios[1], 20005);
  EXPECT_DOUBLE_EQ(all.target.rpy_deg.z(), r.target.rpy_deg.z());
}

TEST(ScenarioJitter, WithoutJitterAPlacementIsExactlyAsWritten) {
  // A row without the key resolves to the numbers written, bit for bit, for
  // every seed: batches of existing scenario files replay as before.
  const ScenarioFile f = parse_scenario_text(kTwoRows, "s.yaml");
  for (std::uint64_t seed = 1; seed < 50; ++seed) {
    const ResolvedScenario r = resolve_scenario(f, f.scenarios[0], seed);
    EXPECT_EQ(r.target.position_m, f.scenarios[0].target.position_m);
    EXPECT_EQ(r.target.rpy_deg, f.scenarios[0].target.rpy_deg);
    EXPECT_EQ(r.rig_start_deg, f.scenarios[0].rig_start_deg);
  }
  // A C-4 row without jitter draws the same source rows and offsets as one
  // with jitter (the jitter has its own stream); the jitter only adds on top.
  const char* plain = R"(scenarios:
  - name: C-1 near
    category: C-1
    target: {position_m: [0.50, 0.00, 0.0], rpy_deg: [0, 0, 90]}
    rig_start_deg: 3.0
  - name: C-3 right
    category: C-3
    target: {position_m: [0.50, 0.071, 0.0], rpy_deg: [0, 0, 90]}
    on_wedge: true
  - name: C-4
    category: C-4
    random_from: [C-1 near, C-3 right]
)";
  const ScenarioFile p = parse_scenario_text(plain, "s.yaml");
  const ScenarioFile j = parse_scenario_text(kJittered, "s.yaml");
  for (std::uint64_t seed = 100; seed < 120; ++seed) {
    const ResolvedScenario a = resolve_scenario(p, p.scenarios[2], seed);
    const ResolvedScenario b = resolve_scenario(j, j.scenarios[2], seed);
    EXPECT_EQ(a.drawn_from, b.drawn_from);
    EXPECT_LE((a.target.position_m - b.target.position_m).head<2>().cwiseAbs().maxCoeff(),
              0.02 + 1e-12);
    EXPECT_LE(std::abs(a.target.rpy_deg.z() - b.target.rpy_deg.z()), 6.0 + 1e-9);
    EXPECT_LE(std::abs(a.rig_start_deg - b.rig_start_deg), 2.0 + 1e-12);
  }
}

}  // namespace
}  // namespace dock6d::tools
