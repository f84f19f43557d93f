// The hardware file: a full file loads with its values and defaults; unknown
// keys, bad values and a servo list that does not match the chain are
// errors at the right line and column.
#include "world/hardware/hardware_file.hpp"

#include <gtest/gtest.h>

#include "world/io/yaml_reader.hpp"

namespace dock6d::world::hardware {
namespace {

const std::string kData = std::string(DOCK6D_SOURCE_DIR) + "/world/data";

TEST(HardwareFile, LoadsEverySection) {
  const std::string text = R"(hardware:
  chain: arm_2modules.yaml
  camera: {width_px: 640, height_px: 480, fx: 500, cx: 320, cy: 240, distortion: [0.1, 0, 0, 0, 0]}
  camera_timeout_s: 2
  rig: {pivot_point_m: [-0.5, 0, -0.3], pivot_axis: [0, 0, 2], wheel_inertia_kg_m2: 0.0026, wheel_max_speed_rad_s: 30}
  bus: {module_timeout_s: 0.8, heartbeat_period_s: 0.05}
  servos:
    - {id: 1}
    - {id: 2, direction: -1, zero_deg: 90, gear_ratio: 2}
    - {id: 3}
    - {id: 4}
    - {id: 5}
    - {id: 6}
)";
  const HardwareSpec s = parse_hardware_file(text, "hw.yaml", kData);
  EXPECT_EQ(s.chain.dof(), 6);
  EXPECT_EQ(s.camera.fx, 500);
  EXPECT_EQ(s.camera.fy, 500);  // defaults to fx
  ASSERT_EQ(s.camera.distortion.size(), 5u);
  EXPECT_EQ(s.camera_timeout_s, 2);
  EXPECT_TRUE(s.rig.known());
  EXPECT_DOUBLE_EQ(s.rig.pivot_axis.z(), 1.0);  // normalised
  EXPECT_DOUBLE_EQ(s.bus.module_timeout_s, 0.8);
  EXPECT_DOUBLE_EQ(s.bus.reconnect_period_s, BusClientOptions{}.reconnect_period_s);
  ASSERT_EQ(s.servos.size(), 6u);
  EXPECT_EQ(s.servos[1].direction, -1);
  EXPECT_NEAR(s.servos[1].zero_rad, M_PI / 2, 1e-12);
  EXPECT_EQ(s.servos[1].gear_ratio, 2);
}

void expect_error(const std::string& text, int line, int column, const std::string& says) {
  try {
    parse_hardware_file(text, "hw.yaml", kData);
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const io::YamlError& e) {
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.column(), column) << e.what();
    EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
  }
}

TEST(HardwareFile, ErrorsSayWhereAndWhat) {
  expect_error("hardware:\n  chain: arm_2modules.yaml\n  camera: {fx: 500}\n  colour: red\n", 4, 3,
               "unknown key 'colour'");
  expect_error("hardware:\n  chain: arm_2modules.yaml\n  camera: {fx: -5}\n", 3, 16,
               "'hardware.camera.fx' is -5 (expected a positive number)");
  expect_error(
      "hardware:\n  chain: arm_2modules.yaml\n  camera: {fx: 500}\n  servos:\n    - {id: 1}\n", 5,
      5, "lists 1 joints, the chain has 6");
  expect_error("hardware:\n  camera: {fx: 500}\n", 2, 3, "missing key 'chain'");
  expect_error("robot: {}\n", 1, 1, "hardware");
}

}  // namespace
}  // namespace dock6d::world::hardware
