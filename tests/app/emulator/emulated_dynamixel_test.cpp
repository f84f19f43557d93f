// The host's Dynamixel chain against the emulator's on loopback: the ping
// and torque enable at start, a sync write moving the world's joints at the
// profile velocity, a sync read bringing them back through the mapping,
// and a silent chain bounded by the reply timeout.
#include "app/emulator/emulated_dynamixel.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>

#include "tests/support/real_time_world.hpp"
#include "world/hardware/dynamixel_joints.hpp"
#include "world/sim/sim_world.hpp"

namespace dock6d::tools::emulator {
namespace {

using Clock = std::chrono::steady_clock;
namespace hw = world::hardware;

// The world stepped in real time with the servo server polled between steps.
class ServoRig {
 public:
  ServoRig() : servos_(rt_.world(), 0) {
    rt_.start([this] {
      if (!silent_.load()) servos_.poll();
    });
  }
  ~ServoRig() { rt_.stop(); }
  std::string url() const { return "tcp://127.0.0.1:" + std::to_string(servos_.port()); }
  void set_silent(bool s) { silent_.store(s); }

 private:
  testing::RealTimeWorld rt_;
  EmulatedDynamixel servos_;
  std::atomic<bool> silent_{false};
};

std::vector<hw::ServoMapping> six_servos() {
  std::vector<hw::ServoMapping> s;
  for (int i = 1; i <= 6; ++i) s.push_back({.id = i});
  return s;
}

TEST(EmulatedDynamixel, SyncWriteMovesTheJointsAndSyncReadReadsThem) {
  ServoRig rig;
  std::string why;
  hw::DynamixelJoints joints(hw::make_transport(*hw::parse_bus_address(rig.url(), &why)),
                             six_servos());
  ASSERT_TRUE(joints.start(1.0, &why)) << why;
  const Eigen::VectorXd start = joints.positions();
  Eigen::VectorXd target = start;
  target[1] += 0.2;
  target[4] -= 0.1;
  joints.command(target, Eigen::VectorXd::Constant(6, 0.5));
  const auto t0 = Clock::now();
  bool moving_seen = false;
  while (std::chrono::duration<double>(Clock::now() - t0).count() < 1.5) {
    ASSERT_TRUE(joints.read());
    moving_seen = moving_seen || joints.moving(1);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_TRUE(moving_seen);
  EXPECT_NEAR(joints.positions()[1], target[1], 0.01);
  EXPECT_NEAR(joints.positions()[4], target[4], 0.01);
  EXPECT_NEAR(joints.positions()[0], start[0], 0.01);
  EXPECT_FALSE(joints.moving(1));
  EXPECT_EQ(joints.stats().missing_replies, 0u);
  EXPECT_EQ(joints.counters().bad_packets(), 0u);
}

TEST(EmulatedDynamixel, ASilentChainCostsOneTimeoutAndIsCounted) {
  ServoRig rig;
  std::string why;
  hw::DynamixelJoints joints(hw::make_transport(*hw::parse_bus_address(rig.url(), &why)),
                             six_servos(), 0.03);
  ASSERT_TRUE(joints.start(1.0, &why)) << why;
  rig.set_silent(true);
  const auto t0 = Clock::now();
  EXPECT_FALSE(joints.read());
  const double took = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_LT(took, 0.1);
  EXPECT_EQ(joints.stats().missing_replies, 6u);
}

}  // namespace
}  // namespace dock6d::tools::emulator
