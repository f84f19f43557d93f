// The host's end of the bus against a scripted bus on loopback: the
// handshake and topology, commands reaching the modules and telemetry
// coming back, heartbeat round trips, a refused version, a silent module
// reported as module_dead within its timeout (never a hang), and
// reconnection after the link drops.
#include "world/hardware/bus_client.hpp"

#include <gtest/gtest.h>

#include <chrono>

#include "tests/support/fake_module_bus.hpp"

namespace dock6d::world::hardware {
namespace {

struct Fixture {
  explicit Fixture(BusClientOptions o = {}) {
    std::string why;
    auto address = parse_bus_address(fake.url(), &why);
    client = std::make_unique<BusClient>(make_transport(*address), o, clock);
  }
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  std::function<double()> clock = [t0 = t0] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  testing::FakeModuleBus fake{2};
  std::unique_ptr<BusClient> client;
};

TEST(BusClient, HandshakeGivesTheTopologyAndCommandsMoveTheModules) {
  Fixture f;
  std::string why;
  ASSERT_TRUE(f.client->start(&why)) << why;
  EXPECT_EQ(f.client->arm_modules(), (std::vector<std::uint8_t>{2, 3}));
  ASSERT_TRUE(f.client->wheel_module());
  EXPECT_EQ(*f.client->wheel_module(), 1);

  f.client->send(3, bus::JointTargets{{{0.2, 2.0}, {-0.1, 2.0}, {0.05, 2.0}}});
  f.client->send(1, bus::WheelSpeed{12.5});
  f.client->poll_until(f.clock() + 0.4);
  EXPECT_NEAR(f.fake.wheel_speed(), 12.5, 1e-3);
  const auto& m3 = f.client->modules().at(3);
  ASSERT_TRUE(m3.state);
  EXPECT_NEAR(m3.state->joint_rad[0], 0.2, 1e-3);
  EXPECT_NEAR(m3.state->joint_rad[1], -0.1, 1e-3);
  ASSERT_TRUE(f.client->modules().at(1).wheel);
  EXPECT_NEAR(f.client->modules().at(1).wheel->speed_rad_s, 12.5, 1e-3);
  // Heartbeats went out and came back within the poll.
  EXPECT_GE(f.client->stats().heartbeat_replies, 2u);
  EXPECT_GT(f.client->stats().last_round_trip_s, 0.0);
  EXPECT_LT(f.client->stats().max_round_trip_s, 0.1);
  EXPECT_TRUE(f.client->health().ok);
  EXPECT_EQ(f.client->counters().bad_frames(), 0u);
}

TEST(BusClient, ARefusedVersionFailsTheStartWithTheReason) {
  Fixture f;
  f.fake.refuse_version(true);
  std::string why;
  EXPECT_FALSE(f.client->start(&why));
  EXPECT_NE(why.find("protocol"), std::string::npos) << why;
}

TEST(BusClient, ASilentBusIsReportedModuleDeadWithinItsTimeout) {
  Fixture f({.module_timeout_s = 0.3});
  std::string why;
  ASSERT_TRUE(f.client->start(&why)) << why;
  f.client->poll_until(f.clock() + 0.1);
  EXPECT_TRUE(f.client->health().ok);
  f.fake.set_silent(true);
  const double silent_at = f.clock();
  double dead_at = -1;
  for (int i = 0; i < 100 && dead_at < 0; ++i) {
    const double until = f.clock() + 0.02;
    f.client->poll_until(until);
    EXPECT_LT(f.clock() - until, 0.02);  // never past its deadline by more than a slice
    if (!f.client->health().ok) dead_at = f.clock();
  }
  ASSERT_GT(dead_at, 0) << "never reported";
  EXPECT_EQ(f.client->health().code, "module_dead");
  EXPECT_GE(dead_at - silent_at, 0.3 - 0.02);
  EXPECT_LT(dead_at - silent_at, 0.5);
  EXPECT_NE(f.client->health().message.find("module"), std::string::npos);
}

TEST(BusClient, ReconnectsAfterTheLinkDrops) {
  Fixture f({.reconnect_period_s = 0.05, .module_timeout_s = 2.0});
  std::string why;
  ASSERT_TRUE(f.client->start(&why)) << why;
  f.client->poll_until(f.clock() + 0.05);
  f.fake.drop_connection();
  // The client notices, reconnects within a poll and shakes hands again.
  for (int i = 0; i < 100 && f.client->stats().reconnects == 0; ++i) {
    f.client->send(1, bus::WheelSpeed{3.0});
    f.client->poll_until(f.clock() + 0.01);
  }
  EXPECT_TRUE(f.client->link_up());
  EXPECT_GE(f.client->stats().reconnects, 1u);
  EXPECT_GE(f.fake.connections(), 2);
  EXPECT_TRUE(f.client->health().ok) << f.client->health().message;
  f.client->send(1, bus::WheelSpeed{4.0});
  f.client->poll_until(f.clock() + 0.1);
  EXPECT_NEAR(f.fake.wheel_speed(), 4.0, 1e-3);
}

}  // namespace
}  // namespace dock6d::world::hardware
