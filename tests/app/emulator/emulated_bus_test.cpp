// The emulator's module bus against the host's BusClient on loopback, over
// the ODE world: the handshake and topology match the world's chain, joint
// and wheel commands reach the world, and each link fault does what it
// says: corrupted frames are counted and dropped by the host's reader (and
// the link still works), dropped frames never arrive, delayed frames arrive
// late, and a disconnect window makes the host reconnect after it.
#include "app/emulator/emulated_bus.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "tests/support/real_time_world.hpp"
#include "world/hardware/bus_client.hpp"
#include "world/sim/sim_world.hpp"

namespace dock6d::tools::emulator {
namespace {

namespace hw = world::hardware;

// The world in real time, its bus polled between steps (as dock6d emulate).
class BusRig {
 public:
  explicit BusRig(LinkFaults faults) : bus_(rt_.world(), 0, faults) {
    rt_.start([this] { bus_.poll(rt_.world().now()); });
  }
  ~BusRig() { rt_.stop(); }
  std::unique_ptr<hw::BusClient> client(hw::BusClientOptions o = {}) {
    std::string why;
    return std::make_unique<hw::BusClient>(
        hw::make_transport(
            *hw::parse_bus_address("tcp://127.0.0.1:" + std::to_string(bus_.port()), &why)),
        o, [t0 = rt_.t0()] { return testing::RealTimeWorld::since(t0); });
  }
  double now() const { return rt_.now_s(); }
  world::sim::SimWorld& world() { return rt_.world(); }
  const EmulatedBusStats& stats() const { return bus_.stats(); }

 private:
  testing::RealTimeWorld rt_;
  EmulatedBus bus_;
};

TEST(EmulatedBus, TopologyIsTheWorldsChainAndCommandsReachIt) {
  BusRig rig({});
  auto c = rig.client();
  std::string why;
  ASSERT_TRUE(c->start(&why)) << why;
  EXPECT_EQ(c->arm_modules(), (std::vector<std::uint8_t>{2, 3}));
  ASSERT_TRUE(c->wheel_module());
  c->send(1, hw::bus::WheelSpeed{8.0});
  c->poll_until(rig.now() + 0.5);
  ASSERT_TRUE(c->modules().at(1).wheel);
  EXPECT_NEAR(c->modules().at(1).wheel->speed_rad_s, 8.0, 0.5);
  ASSERT_TRUE(c->modules().at(3).state);
  EXPECT_EQ(c->modules().at(3).state->joint_rad.size(), 3u);
  EXPECT_EQ(c->counters().bad_frames(), 0u);
}

TEST(EmulatedBus, CorruptedFramesAreCountedAndDroppedAndTheLinkWorks) {
  BusRig rig({.corrupt = 0.2, .seed = 5});
  auto c = rig.client({.handshake_timeout_s = 2.0});
  std::string why;
  // The handshake may need a second try when its reply was corrupted.
  bool up = c->start(&why) || c->start(&why) || c->start(&why);
  ASSERT_TRUE(up) << why;
  c->poll_until(rig.now() + 1.0);
  EXPECT_GT(rig.stats().corrupted, 10u);
  EXPECT_GT(c->counters().bad_frames(), 10u);
  EXPECT_GT(c->counters().messages, 100u);
  EXPECT_TRUE(c->health().ok);
}

TEST(EmulatedBus, DroppedFramesNeverArrive) {
  BusRig rig({.drop = 0.5, .seed = 6});
  auto c = rig.client({.handshake_timeout_s = 2.0});
  std::string why;
  bool up = false;
  for (int i = 0; i < 10 && !up; ++i) up = c->start(&why);
  ASSERT_TRUE(up) << why;
  c->poll_until(rig.now() + 1.0);
  EXPECT_GT(rig.stats().dropped, 50u);
  EXPECT_EQ(c->counters().bad_frames(), 0u);  // lost, not damaged
  EXPECT_NEAR(static_cast<double>(rig.stats().dropped) /
                  static_cast<double>(rig.stats().dropped + rig.stats().frames_out),
              0.5, 0.1);
}

TEST(EmulatedBus, DelayedFramesArriveLate) {
  BusRig rig({.delay_s = 0.08});
  auto c = rig.client();
  std::string why;
  ASSERT_TRUE(c->start(&why)) << why;
  c->poll_until(rig.now() + 0.6);
  EXPECT_GT(c->stats().heartbeat_replies, 0u);
  // The emulator delays a frame by the world's clock, the host times it by
  // the wall clock: on a loaded machine the world lags and then catches up,
  // and a round trip measured 0.069 s for the 0.08 s delay. An undelayed
  // round trip on loopback is about a millisecond.
  EXPECT_GT(c->stats().last_round_trip_s, 0.04);
  EXPECT_LT(c->stats().last_round_trip_s, 0.2);
}

TEST(EmulatedBus, ADisconnectWindowMakesTheHostReconnectAfterIt) {
  BusRig rig({.disconnect_at_s = 0.5, .disconnect_s = 0.4});
  auto c = rig.client({.reconnect_period_s = 0.05, .module_timeout_s = 2.0});
  std::string why;
  ASSERT_TRUE(c->start(&why)) << why;
  c->poll_until(1.5);
  EXPECT_EQ(rig.stats().disconnects, 1u);
  EXPECT_EQ(rig.stats().connections, 2u);
  EXPECT_EQ(c->stats().reconnects, 1u);
  EXPECT_TRUE(c->link_up());
  EXPECT_TRUE(c->health().ok) << c->health().message;
}

}  // namespace
}  // namespace dock6d::tools::emulator
