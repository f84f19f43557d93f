// The strict YAML reader (issue 13): typed, unit-aware reads, unknown keys
// with did-you-mean, and file:line:column on every error.
#include "world/io/yaml_reader.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "tests/support/what_thrown.hpp"

namespace dock6d::world::io {
namespace {

// The what() of the YamlError that f throws ("" if none).
template <class F>
std::string error_of(F&& f) {
  return testing::what_thrown<YamlError>(std::forward<F>(f));
}

TEST(YamlReader, TypedOptionalReadsKeepDefaultsAndFinishAcceptsAskedKeys) {
  const YAML::Node n = parse_yaml(
      "step_s: 0.002\ncount: 3\nseed: 18446744073709551615\nfast: yes\nname: rig\n"
      "size_m: [1, 2]\npos_m: [1, 2, 3]\nlist: [4, 5, 6, 7]\nnames: [a, b]\n",
      "w.yaml");
  MapReader r(n, "w.yaml");
  double step = 0.001, absent = 7;
  int count = 0;
  std::uint64_t seed = 0;
  bool fast = false;
  std::string name;
  Eigen::Vector2d size = Eigen::Vector2d::Zero();
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();
  std::vector<double> list;
  std::vector<std::string> names;
  EXPECT_TRUE(r.get("step_s", step, Range::in(1e-5, 0.01)));
  EXPECT_FALSE(r.get("absent_s", absent));
  EXPECT_TRUE(r.get("count", count, Range::in(1, 10)));
  EXPECT_TRUE(r.get("seed", seed));
  EXPECT_TRUE(r.get("fast", fast));
  EXPECT_TRUE(r.get("name", name, Text::kNonEmpty));
  EXPECT_TRUE(r.get("size_m", size));
  EXPECT_TRUE(r.get("pos_m", pos));
  EXPECT_TRUE(r.get("list", list, Count::at_least(2)));
  EXPECT_TRUE(r.get("names", names));
  EXPECT_NO_THROW(r.finish());
  EXPECT_EQ(step, 0.002);
  EXPECT_EQ(absent, 7);  // absent: untouched
  EXPECT_EQ(count, 3);
  EXPECT_EQ(seed, 18446744073709551615ULL);
  EXPECT_TRUE(fast);
  EXPECT_EQ(name, "rig");
  EXPECT_EQ(size, Eigen::Vector2d(1, 2));
  EXPECT_EQ(pos, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(list, (std::vector<double>{4, 5, 6, 7}));
  EXPECT_EQ(names, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(r.known_keys().front(), "step_s");
}

TEST(YamlReader, NumbersParseExactlyAsYamlCppDoes) {
  // The loaders ported onto the reader must read the same bits as before.
  for (const char* text : {"0.1", "1e-5", "-3.25", "2.5e+3", "0.0005", "81.3"}) {
    const YAML::Node n = YAML::Load(text);
    EXPECT_EQ(read_number(n, "f", "x"), n.as<double>()) << text;
  }
  const YAML::Node deg = YAML::Load("[81.3, -90, 0.5]");
  MapReader r(YAML::Load("{rpy_deg: [81.3, -90, 0.5], turn_deg: 81.3}"), "f");
  Eigen::Vector3d rpy;
  r.get_radians("rpy_deg", rpy);
  const double kDeg = M_PI / 180.0;  // what the loaders multiplied by
  EXPECT_EQ(rpy, Eigen::Vector3d(81.3, -90, 0.5) * kDeg);
  EXPECT_EQ(r.radians("turn_deg"), 81.3 * kDeg);
}

TEST(YamlReader, WholeNumbersMayBeWrittenWithAFraction) {
  MapReader r(YAML::Load("{runs: 10.0, hex: 0x10, half: 1.5}"), "f.yaml");
  EXPECT_EQ(r.integer("runs"), 10);
  EXPECT_EQ(r.integer("hex"), 16);
  EXPECT_EQ(error_of([&] { r.integer("half"); }),
            "f.yaml:1:31: 'half' is not an integer: '1.5' (expected a whole number)");
}

TEST(YamlReader, ErrorsSayWhereWhatAndWhatWasExpected) {
  const std::string text =
      "camera:\n  fps: -3\n  hfov_deg: 200\n  name: [1]\n  rate: fast\n  k: .inf\n"
      "  pos_m: [1, 2]\n  seed: -1\n  on: maybe\n";
  const YAML::Node root = parse_yaml(text, "w.yaml");
  MapReader r(root["camera"], "w.yaml", "camera");
  EXPECT_EQ(error_of([&] { r.number("fps", Range::in(0.1, 1000)); }),
            "w.yaml:2:8: 'camera.fps' is -3 (expected a number in [0.1, 1000])");
  EXPECT_EQ(error_of([&] { r.number("hfov_deg", Range::in(1, 170)); }),
            "w.yaml:3:13: 'camera.hfov_deg' is 200 deg (expected a number in [1, 170] (deg))");
  EXPECT_EQ(error_of([&] { r.number("name"); }),
            "w.yaml:4:9: 'camera.name' must be a number, not a list of 1 (expected e.g. "
            "camera.name: 1.5)");
  EXPECT_EQ(error_of([&] { r.number("rate"); }),
            "w.yaml:5:9: 'camera.rate' is not a number: 'fast' (expected a number)");
  EXPECT_EQ(error_of([&] { r.number("k"); }),
            "w.yaml:6:6: 'camera.k' is not finite: '.inf' (expected a finite number)");
  EXPECT_EQ(error_of([&] { r.vector3("pos_m"); }),
            "w.yaml:7:10: 'camera.pos_m' has 2 values (expected a list of 3 numbers)");
  EXPECT_EQ(error_of([&] { r.numbers("fps", Count::exactly(2)); }),
            "w.yaml:2:8: 'camera.fps' must be a list of 2 numbers, not '-3' (expected e.g. "
            "camera.fps: [x, y])");
  std::uint64_t seed = 0;
  EXPECT_NE(error_of([&] {
              r.get("seed", seed);
            }).find("w.yaml:8:9: 'camera.seed' must be a non-negative whole number"),
            std::string::npos);
  bool on = false;
  EXPECT_EQ(error_of([&] { r.get("on", on); }),
            "w.yaml:9:7: 'camera.on' must be true or false, not 'maybe' (expected a boolean)");
  EXPECT_EQ(error_of([&] { r.number("missing"); }),
            "w.yaml:2:3: missing key 'missing' in camera (expected missing: ...)");
}

TEST(YamlReader, RangesDescribeThemselvesWithTheKeysUnit) {
  MapReader r(YAML::Load("{speed_rad_s: -1, angle_deg: 60, mass_kg: -2, timeout_s: 0}"), "f");
  EXPECT_NE(error_of([&] {
              r.number("speed_rad_s", Range::positive());
            }).find("'speed_rad_s' is -1 rad/s (expected a positive number (rad/s))"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              r.number("angle_deg", Range::in_half_open(0, 60));
            }).find("'angle_deg' is 60 deg (expected a number in [0, 60) (deg))"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              r.number("mass_kg", Range::non_negative());
            }).find("'mass_kg' is -2 kg (expected a number >= 0 (kg))"),
            std::string::npos);
  EXPECT_NE(error_of([&] { r.number("timeout_s", Range::above(0)); }).find("a positive number"),
            std::string::npos);
  // In range: the radians are the degrees converted.
  EXPECT_DOUBLE_EQ(r.radians("angle_deg", Range::in(0, 90)), M_PI / 3);
}

TEST(YamlReader, UnitsComeFromTheKeySuffix) {
  EXPECT_EQ(unit_of("timeout_s").symbol, "s");
  EXPECT_EQ(unit_of("rpy_deg").symbol, "deg");
  EXPECT_DOUBLE_EQ(unit_of("rpy_deg").to_si, M_PI / 180);
  EXPECT_EQ(unit_of("max_speed_rad_s").symbol, "rad/s");
  EXPECT_EQ(unit_of("viscous_nm_s").symbol, "N m s");
  EXPECT_EQ(unit_of("gravity_m_s2").symbol, "m/s^2");
  EXPECT_EQ(unit_of("servo_gain_1_s").symbol, "1/s");
  EXPECT_EQ(unit_of("max_torque_nm").symbol, "N m");
  EXPECT_EQ(unit_of("width_px").symbol, "px");
  EXPECT_EQ(unit_of("force_n").symbol, "N");
  EXPECT_EQ(unit_of("dock_error_mm").to_si, 1e-3);
  EXPECT_TRUE(unit_of("friction").empty());
  EXPECT_TRUE(unit_of("s").empty());    // a suffix needs a name before it
  EXPECT_TRUE(unit_of("fps").empty());  // not "_s"
  // An angle read from a key that says no angle unit is a bug in the loader.
  MapReader r(YAML::Load("{angle: 3}"), "f");
  EXPECT_THROW(r.radians("angle"), std::logic_error);
}

TEST(YamlReader, UnknownKeysSuggestTheClosestKnownKey) {
  const YAML::Node n = parse_yaml("height_m: 0.5\nstatic_frction_nm: 0.1\ncolour: red\n", "w.yaml");
  MapReader r(n, "w.yaml", "pivot");
  double h = 0, s = 0, k = 0;
  r.get("height_m", h);
  r.get("static_friction_nm", s);
  r.get("kinetic_friction_nm", k);
  const auto unknown = r.unknown_keys();
  ASSERT_EQ(unknown.size(), 2u);
  EXPECT_STREQ(unknown[0].what(),
               "w.yaml:2:1: unknown key 'static_frction_nm' in pivot (expected one of: height_m, "
               "static_friction_nm, kinetic_friction_nm; did you mean 'static_friction_nm'?)");
  EXPECT_EQ(unknown[1].line(), 3);
  EXPECT_EQ(std::string(unknown[1].what()).find("did you mean"), std::string::npos)
      << "colour is no typo of any known key: " << unknown[1].what();
  EXPECT_EQ(error_of([&] { r.finish(); }), unknown[0].what());
}

TEST(YamlReader, EditDistanceCountsEditsAndSwaps) {
  EXPECT_EQ(edit_distance("", ""), 0u);
  EXPECT_EQ(edit_distance("abc", ""), 3u);
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(edit_distance("sedd", "seed"), 1u);
  EXPECT_EQ(edit_distance("sede", "seed"), 1u);  // a swap
  EXPECT_EQ(closest_match("rig_strat_deg", {"runs", "rig_start_deg", "seed"}), "rig_start_deg");
  EXPECT_EQ(closest_match("xyz", {"xyz_m", "rpy_deg"}), "xyz_m");  // two edits
  EXPECT_EQ(closest_match("rpy", {"xyz_m", "rpy_deg"}), "");       // four: too far
  EXPECT_EQ(closest_match("ab", {"xy", "abcd"}), "");              // two letters: one edit at most
  EXPECT_EQ(closest_match("sed", {"seed", "send"}), "seed");       // a tie goes to the first
}

TEST(YamlReader, MappingShapeIsChecked) {
  EXPECT_EQ(error_of([] { MapReader(YAML::Load("[1, 2]"), "f.yaml", "", "the world file"); }),
            "f.yaml:1:1: the world file must be a mapping, not a list of 2 (expected key: value "
            "pairs)");
  EXPECT_EQ(error_of([] { MapReader(parse_yaml("a: 1\nb: 2\na: 3\n", "f.yaml"), "f.yaml"); }),
            "f.yaml:3:1: duplicate key 'a' in the file (expected each key once)");
  EXPECT_NE(error_of([] {
              MapReader(parse_yaml("[1]: 2\n", "f.yaml"), "f.yaml");
            }).find("f.yaml:1:1: a key in the file must be a plain name"),
            std::string::npos);
}

TEST(YamlReader, SyntaxErrorsHaveTheirPosition) {
  try {
    parse_yaml("a:\n  b: x\n  - y\n", "s.yaml");
    FAIL();
  } catch (const YamlError& e) {
    EXPECT_EQ(e.file(), "s.yaml");
    EXPECT_EQ(e.line(), 3);
    EXPECT_NE(e.message().find("YAML syntax error"), std::string::npos) << e.what();
  }
}

TEST(YamlReader, OnlyRegularFilesAreRead) {
  EXPECT_EQ(error_of([] { read_text_file("/no/such.yaml", "world file"); }),
            "/no/such.yaml:1:1: cannot open the file: it does not exist (expected a readable "
            "world file)");
  EXPECT_NE(error_of([] { read_text_file("/dev/zero"); })
                .find("/dev/zero:1:1: cannot open the "
                      "file: not a regular file"),
            std::string::npos);
  const std::string fifo = (std::filesystem::temp_directory_path() /
                            ("dock6d_yaml_reader_fifo_" + std::to_string(getpid())))
                               .string();
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_NE(error_of([&] { read_text_file(fifo); }).find("not a regular file"), std::string::npos);
  std::filesystem::remove(fifo);
  const std::string path = ::testing::TempDir() + "yaml_reader_ok.yaml";
  std::ofstream(path) << "a: 1\n";
  EXPECT_EQ(load_yaml_file(path)["a"].as<int>(), 1);
}

TEST(YamlReader, ErrorListCollectsEveryProblemInOrder) {
  const YAML::Node n = parse_yaml("runs: x\nseed: -1\nname: ok\n", "s.yaml");
  MapReader r(n, "s.yaml");
  ErrorList errors;
  int runs = 0;
  std::uint64_t seed = 0;
  std::string name;
  EXPECT_FALSE(errors.attempt([&] { r.get("runs", runs); }));
  EXPECT_FALSE(errors.attempt([&] { r.get("seed", seed); }));
  EXPECT_TRUE(errors.attempt([&] { r.get("name", name); }));
  errors.add("s.yaml", n["name"].Mark(), "a note");
  ASSERT_EQ(errors.size(), 3u);
  EXPECT_EQ(errors.errors()[0].line(), 1);
  EXPECT_EQ(errors.errors()[1].line(), 2);
  EXPECT_EQ(errors.text().substr(errors.text().rfind('\n') + 1), "s.yaml:3:7: a note");
  EXPECT_EQ(name, "ok");
}

TEST(YamlReader, PositionOfANodeWithoutOne) {
  EXPECT_EQ(where("f.yaml", YAML::Node()), "f.yaml:1:1");
  const YamlError e("f.yaml", 0, 0, "no position");
  EXPECT_STREQ(e.what(), "f.yaml: no position");
}

}  // namespace
}  // namespace dock6d::world::io
