// The hardware Robot over a scripted bus on loopback: joint and wheel
// commands reach the modules and the encoders come back through the
// interface the skills use; wait() keeps its rate on the wall clock and
// counts overruns; a dead bus shows in health(), not as a hang; the latch
// command and its dock status round-trip.
#include "world/hardware/hardware_robot.hpp"

#include <gtest/gtest.h>

#include <thread>

#include "tests/support/fake_module_bus.hpp"
#include "world/model/chain_io.hpp"

namespace dock6d::world::hardware {
namespace {

HardwareSpec spec_for_test() {
  HardwareSpec s;
  s.chain = model::load_default_arm(2);
  s.camera.fx = s.camera.fy = 500;
  s.camera.cx = 320;
  s.camera.cy = 240;
  s.rig.wheel_inertia_kg_m2 = 0.0026;
  s.rig.wheel_max_speed_rad_s = 30;
  s.bus.module_timeout_s = 0.3;
  return s;
}

std::unique_ptr<HardwareRobot> connect(testing::FakeModuleBus& fake,
                                       const HardwareSpec& s = spec_for_test()) {
  std::string why;
  auto robot = HardwareRobot::connect(s, *parse_bus_address(fake.url(), &why), "", &why);
  EXPECT_TRUE(robot) << why;
  return robot;
}

TEST(HardwareRobot, CommandsReachTheModulesAndEncodersComeBack) {
  testing::FakeModuleBus fake(2);
  auto robot = connect(fake);
  ASSERT_TRUE(robot);
  ASSERT_EQ(robot->chain().dof(), 6);
  Eigen::VectorXd target(6);
  target << 0.1, -0.2, 0.3, 0.05, -0.05, 0.15;
  robot->command_joints(target, 1.0);
  robot->command_wheel_speed(50.0);  // clamped to the data sheet's 30
  for (int i = 0; i < 25; ++i) robot->wait(0.02);
  EXPECT_TRUE(robot->joint_positions().isApprox(target, 1e-3)) << robot->joint_positions();
  EXPECT_NEAR(fake.wheel_speed(), 30.0, 1e-3);
  EXPECT_NEAR(robot->wheel_speed(), 30.0, 1e-3);
  EXPECT_TRUE(robot->health().ok);
  EXPECT_THROW(robot->command_joints(Eigen::VectorXd::Zero(5), 1.0), std::invalid_argument);
}

TEST(HardwareRobot, JointsMoveNoFasterThanCommanded) {
  testing::FakeModuleBus fake(2);
  auto robot = connect(fake);
  ASSERT_TRUE(robot);
  Eigen::VectorXd target = Eigen::VectorXd::Zero(6);
  target[0] = 1.0;
  robot->command_joints(target, 0.5);
  const double t0 = robot->now();
  for (int i = 0; i < 10; ++i) robot->wait(0.02);
  const double moved = robot->joint_positions()[0];
  const double elapsed = robot->now() - t0;
  EXPECT_GT(moved, 0.05);
  EXPECT_LT(moved, 0.5 * elapsed + 0.02);
}

TEST(HardwareRobot, WaitKeepsTheRateAndCountsOverruns) {
  testing::FakeModuleBus fake(2);
  auto robot = connect(fake);
  ASSERT_TRUE(robot);
  robot->wait(0.02);
  const double t0 = robot->now();
  for (int i = 0; i < 20; ++i) robot->wait(0.02);
  EXPECT_NEAR(robot->now() - t0, 0.4, 0.03);
  EXPECT_EQ(robot->timing().overruns, 0u);
  std::this_thread::sleep_for(std::chrono::milliseconds(60));  // a tick's work took too long
  robot->wait(0.02);
  EXPECT_EQ(robot->timing().overruns, 1u);
  EXPECT_NEAR(robot->timing().last_overrun_s, 0.04, 0.015);
  // The rate resumes from there.
  const double t1 = robot->now();
  for (int i = 0; i < 5; ++i) robot->wait(0.02);
  EXPECT_NEAR(robot->now() - t1, 0.1, 0.02);
  EXPECT_EQ(robot->timing().overruns, 1u);
}

TEST(HardwareRobot, LatchRoundTripsThroughTheEndModule) {
  testing::FakeModuleBus fake(2);
  auto robot = connect(fake);
  ASSERT_TRUE(robot);
  EXPECT_FALSE(robot->dock_status().latched);
  robot->command_latch(true);
  for (int i = 0; i < 10; ++i) robot->wait(0.01);
  EXPECT_EQ(fake.latch_commands(), 1);
  EXPECT_TRUE(robot->dock_status().latched);
  robot->command_latch(false);
  for (int i = 0; i < 10; ++i) robot->wait(0.01);
  EXPECT_FALSE(robot->dock_status().latched);
  EXPECT_EQ(robot->dock_status().message, "released");
}

TEST(HardwareRobot, ADeadBusShowsInHealthAndWaitStillReturns) {
  testing::FakeModuleBus fake(2);
  auto robot = connect(fake);
  ASSERT_TRUE(robot);
  fake.set_silent(true);
  const double t0 = robot->now();
  for (int i = 0; i < 30 && robot->health().ok; ++i) robot->wait(0.02);
  EXPECT_FALSE(robot->health().ok);
  EXPECT_EQ(robot->health().code, "module_dead");
  EXPECT_LT(robot->now() - t0, 0.45);
}

TEST(HardwareRobot, NoBusIsModuleDeadAtConnect) {
  std::uint16_t port = 0;
  {
    asio::io_context io;
    asio::ip::tcp::acceptor a(io, {asio::ip::make_address("127.0.0.1"), 0});
    port = a.local_endpoint().port();
  }
  std::string why;
  auto robot = HardwareRobot::connect(
      spec_for_test(), *parse_bus_address("tcp://127.0.0.1:" + std::to_string(port), &why), "",
      &why);
  EXPECT_FALSE(robot);
  EXPECT_EQ(why.rfind("module_dead", 0), 0u) << why;
}

TEST(HardwareRobot, AChainThatDoesNotMatchTheBusIsRefused) {
  testing::FakeModuleBus fake(3);  // 9 joints on the bus, 6 in the file
  std::string why;
  auto robot =
      HardwareRobot::connect(spec_for_test(), *parse_bus_address(fake.url(), &why), "", &why);
  EXPECT_FALSE(robot);
  EXPECT_NE(why.find("9 arm joints"), std::string::npos) << why;
}

}  // namespace
}  // namespace dock6d::world::hardware
