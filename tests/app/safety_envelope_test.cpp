// The safety envelope (app/safety_envelope.hpp): each guard fires when it
// should and only then, and the abort brings the arm back and the wheel to
// rest. A kinematic fake robot stands below it: joints go to their targets
// at the commanded speed unless blocked, the wheel reads what it was sent.
#include "app/safety_envelope.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "world/io/yaml_reader.hpp"
#include "world/sim/sim_world.hpp"
#include "world/sim/world_options.hpp"

namespace dock6d::tools {
namespace {

using namespace dock6d::world;

model::Chain two_joint_chain() {
  model::ModuleSpec m;
  m.name = "m";
  for (int i = 0; i < 2; ++i) {
    model::JointSpec j;
    j.name = "j" + std::to_string(i);
    j.lower_rad = -1.0;
    j.upper_rad = 1.0;
    j.max_speed_rad_s = 1.0;
    m.joints.push_back(j);
  }
  m.links.resize(3);
  model::Chain c;
  c.modules.push_back(m);
  return c;
}

class FakeRobot final : public Robot {
 public:
  FakeRobot() : chain_(two_joint_chain()), q_(Eigen::VectorXd::Zero(2)), target_(q_) {}
  double now() const override { return t_; }
  void wait(double dt) override {
    t_ += dt;
    for (int i = 0; i < q_.size(); ++i) {
      if (blocked_) continue;
      const double step = speed_ * dt;
      const double d = target_[i] - q_[i];
      q_[i] += std::abs(d) <= step ? d : (d > 0 ? step : -step);
    }
    if (wheel_follows_) wheel_ = wheel_cmd_;
  }
  Eigen::VectorXd joint_positions() const override {
    ++reads_;
    return q_;
  }
  void command_joints(const Eigen::VectorXd& t, double s) override {
    target_ = t;
    speed_ = s;
    ++joint_commands_;
  }
  double wheel_speed() const override { return wheel_; }
  void command_wheel_speed(double w) override { wheel_cmd_ = w; }
  std::optional<CameraFrame> camera_frame() override { return std::nullopt; }
  CameraIntrinsics camera_intrinsics() const override { return {}; }
  void command_latch(bool l) override { latch_cmd_ = l; }
  DockStatus dock_status() const override { return {latched_, contact_, ""}; }
  const model::Chain& chain() const override { return chain_; }
  bool aggregate_latched_module(std::string*) override { return false; }
  RigInfo rig() const override {
    RigInfo r;
    r.wheel_inertia_kg_m2 = 2.6e-3;
    r.wheel_max_speed_rad_s = 30;
    return r;
  }

  model::Chain chain_;
  double t_ = 0;
  Eigen::VectorXd q_, target_;
  double speed_ = 0;
  double wheel_ = 0, wheel_cmd_ = 0;
  bool wheel_follows_ = true;
  bool blocked_ = false, contact_ = false, latched_ = false, latch_cmd_ = false;
  mutable int reads_ = 0;
  int joint_commands_ = 0;
};

Eigen::VectorXd v2(double a, double b) { return (Eigen::VectorXd(2) << a, b).finished(); }

// A skill that reads the joints and the wheel each 20 ms tick for `s` seconds.
void tick_for(SafetyEnvelope& e, double s) {
  for (double t = 0; t < s - 1e-9; t += 0.02) {
    e.joint_positions();
    e.wheel_speed();
    e.wait(0.02);
  }
}

bool has_guard(const std::vector<SafetyEnvelope::Event>& events, const std::string& guard) {
  for (const auto& ev : events)
    if (ev.guard == guard) return true;
  return false;
}

TEST(SafetyEnvelope, PassesCommandsWithinTheLimitsOnUntouched) {
  FakeRobot r;
  SafetyEnvelope e(r);
  e.command_joints(v2(0.5, -0.5), 0.4);
  e.command_wheel_speed(10);
  EXPECT_EQ(r.target_, v2(0.5, -0.5));
  EXPECT_DOUBLE_EQ(r.speed_, 0.4);
  EXPECT_DOUBLE_EQ(r.wheel_cmd_, 10);
  tick_for(e, 3.0);
  EXPECT_TRUE(e.take_events().empty());
  EXPECT_FALSE(e.stopped());
  EXPECT_NEAR(r.q_[0], 0.5, 1e-9);
}

TEST(SafetyEnvelope, ClampsJointTargetsToTheChainsLimitsAndSaysSoOnce) {
  FakeRobot r;
  SafetyEnvelope e(r);
  e.command_joints(v2(1.4, -0.2), 0.5);
  EXPECT_DOUBLE_EQ(r.target_[0], 1.0);
  EXPECT_DOUBLE_EQ(r.target_[1], -0.2);
  e.command_joints(v2(1.5, -0.2), 0.5);  // still clamped: not logged again
  const auto events = e.take_events();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].guard, "joint_limit");
  EXPECT_FALSE(events[0].stop);
}

TEST(SafetyEnvelope, ClampsTheWheelIntoItsRange) {
  FakeRobot r;
  SafetyEnvelope e(r);
  e.wait(0.1);
  e.command_wheel_speed(45);
  EXPECT_DOUBLE_EQ(r.wheel_cmd_, 30);
  EXPECT_TRUE(has_guard(e.take_events(), "wheel_limit"));
  e.wait(0.1);
  e.command_wheel_speed(-3);
  EXPECT_DOUBLE_EQ(r.wheel_cmd_, 0);
}

TEST(SafetyEnvelope, SlewsAWheelStepAboveTheAccelerationLimit) {
  FakeRobot r;
  SafetyEnvelope e(r, {.wheel_max_accel_rad_s2 = 100});
  e.wait(0.02);
  e.command_wheel_speed(10);  // 10 rad/s at once would be 500 rad/s^2 over 20 ms
  EXPECT_NEAR(r.wheel_cmd_, 2.0, 1e-9);
  EXPECT_TRUE(has_guard(e.take_events(), "wheel_limit"));
  for (int i = 0; i < 3; ++i) e.wait(0.02);
  EXPECT_NEAR(r.wheel_cmd_, 8.0, 1e-9);
  for (int i = 0; i < 3; ++i) e.wait(0.02);
  EXPECT_DOUBLE_EQ(r.wheel_cmd_, 10.0);
}

TEST(SafetyEnvelope, WatchdogHoldsTheArmWhenTheSkillsFallSilentMidMove) {
  FakeRobot r;
  SafetyEnvelope e(r, {.watchdog_s = 0.5});
  e.joint_positions();
  e.command_joints(v2(0.9, 0.0), 0.1);        // 9 s of travel
  for (int i = 0; i < 50; ++i) e.wait(0.02);  // 1 s without a call
  const auto events = e.take_events();
  ASSERT_TRUE(has_guard(events, "watchdog"));
  const double held = r.target_[0];
  EXPECT_LT(held, 0.1);  // holding near where it was (0.05 rad moved), not at 0.9
  for (int i = 0; i < 50; ++i) e.wait(0.02);
  EXPECT_NEAR(r.q_[0], held, 1e-9);
  EXPECT_FALSE(e.stopped());  // a hold, not an abort
}

TEST(SafetyEnvelope, WatchdogLeavesALongMoveAloneWhileTheSkillsKeepReading) {
  FakeRobot r;
  SafetyEnvelope e(r, {.watchdog_s = 0.5});
  e.command_joints(v2(0.9, 0.0), 0.1);
  tick_for(e, 3.0);
  EXPECT_FALSE(has_guard(e.take_events(), "watchdog"));
  EXPECT_DOUBLE_EQ(r.target_[0], 0.9);
}

TEST(SafetyEnvelope, WatchdogLeavesAnArmThatHasArrivedAlone) {
  FakeRobot r;
  SafetyEnvelope e(r, {.watchdog_s = 0.5});
  e.command_joints(v2(0.2, 0.0), 1.0);
  tick_for(e, 1.0);
  for (int i = 0; i < 100; ++i) e.wait(0.02);  // silent, but there
  EXPECT_TRUE(e.take_events().empty());
}

TEST(SafetyEnvelope, ContactGuardStopsAnArmPressingIntoSomethingUnlatched) {
  FakeRobot r;
  SafetyEnvelope e(r, {.contact_tracking_error_rad = 0.1, .contact_hold_s = 0.3});
  e.command_joints(v2(0.8, 0.0), 0.5);
  tick_for(e, 0.2);
  r.contact_ = true;
  r.blocked_ = true;  // the target does not give way
  tick_for(e, 0.3);
  EXPECT_FALSE(e.stopped());  // 0.1 rad behind only after 0.2 s, then 0.3 s more
  tick_for(e, 0.4);
  ASSERT_TRUE(e.stopped());
  EXPECT_EQ(e.stop_reason().substr(0, 8), "contact:");
  const auto events = e.take_events();
  ASSERT_FALSE(events.empty());
  EXPECT_TRUE(events.back().stop);
}

TEST(SafetyEnvelope, ContactGuardLeavesTouchingWithoutPressingAlone) {
  FakeRobot r;
  SafetyEnvelope e(r, {.contact_tracking_error_rad = 0.1, .contact_hold_s = 0.3});
  e.command_joints(v2(0.8, 0.0), 0.5);
  r.contact_ = true;  // touching, but the arm slides on freely
  tick_for(e, 2.0);
  EXPECT_FALSE(e.stopped());
  r.blocked_ = true;  // held back, but latched: the dock holds the target
  r.latched_ = true;
  e.command_joints(v2(-0.8, 0.0), 0.5);
  tick_for(e, 2.0);
  EXPECT_FALSE(e.stopped());
  r.latched_ = false;  // held back in the air (no contact): a stall, not this guard
  r.contact_ = false;
  tick_for(e, 2.0);
  EXPECT_FALSE(e.stopped());
}

TEST(SafetyEnvelope, RigSpeedGuardStopsWhenTheWheelsReactionWouldFlingTheRig) {
  FakeRobot r;
  SafetyEnvelope e(r, {.rig_max_speed_rad_s = 0.1});
  tick_for(e, 0.1);
  e.command_wheel_speed(10);  // 2.6e-3 / 0.5 * 10 = 0.052 rad/s: within the limit
  tick_for(e, 0.2);
  EXPECT_FALSE(e.stopped());
  EXPECT_NEAR(std::abs(e.predicted_rig_speed_rad_s()), 0.052, 0.01);
  e.command_wheel_speed(30);  // 0.104 more, before friction has slowed it much
  tick_for(e, 0.2);
  ASSERT_TRUE(e.stopped());
  EXPECT_EQ(e.stop_reason().substr(0, 10), "rig_speed:");
}

TEST(SafetyEnvelope, RigSpeedPredictionDecaysWithThePivotsFriction) {
  FakeRobot r;
  SafetyEnvelope e(r, {.rig_max_speed_rad_s = 0.1});
  tick_for(e, 0.1);
  e.command_wheel_speed(10);
  tick_for(e, 5.0);  // friction 0.015 / 0.5 = 0.03 rad/s^2 stops 0.052 rad/s in under 2 s
  EXPECT_NEAR(e.predicted_rig_speed_rad_s(), 0.0, 1e-12);
  e.command_wheel_speed(30);  // a second jump from rest: 0.104 rad/s
  tick_for(e, 0.1);
  EXPECT_TRUE(e.stopped());
}

TEST(SafetyEnvelope, AbortRetracesTheWayBackAndBringsTheWheelToRest) {
  FakeRobot r;
  SafetyEnvelope e(r, {.retract_speed_rad_s = 0.5, .wheel_rest_accel_rad_s2 = 5});
  e.command_wheel_speed(10);
  e.command_joints(v2(0.6, -0.4), 0.5);
  tick_for(e, 2.0);
  ASSERT_NEAR(r.q_[0], 0.6, 1e-9);
  e.stop("test", "a test stop");
  EXPECT_FALSE(e.at_rest());
  e.command_joints(v2(0.9, 0.9), 1.0);  // ignored from now on
  e.command_wheel_speed(20);
  EXPECT_DOUBLE_EQ(r.wheel_cmd_, 10);
  for (int i = 0; i < 400 && !e.at_rest(); ++i) e.wait(0.02);
  EXPECT_TRUE(e.at_rest());
  EXPECT_NEAR(r.q_[0], 0.0, 0.03);  // back where it came from
  EXPECT_NEAR(r.q_[1], 0.0, 0.03);
  EXPECT_DOUBLE_EQ(r.wheel_cmd_, 0.0);
  EXPECT_EQ(e.stop_reason(), "test: a test stop");
}

TEST(SafetyEnvelope, AbortHoldsALatchedArmRatherThanDragTheTarget) {
  FakeRobot r;
  SafetyEnvelope e(r);
  e.command_joints(v2(0.6, 0.0), 0.5);
  tick_for(e, 2.0);
  r.latched_ = true;
  e.stop("test", "latched");
  for (int i = 0; i < 100; ++i) e.wait(0.02);
  EXPECT_NEAR(r.q_[0], 0.6, 1e-9);
  EXPECT_TRUE(e.at_rest());
}

// The rig-speed guard against ground truth, in the ODE world: the wheel
// jumps from rest to `jump_rad_s`; the envelope predicts the rig's speed
// from the wheel's reaction. Returns the largest true and predicted rig
// speeds over 1 s and whether the guard stopped the robot.
struct RigRun {
  double true_peak_rad_s = 0, predicted_peak_rad_s = 0;
  bool stopped = false;
  std::string reason;
};
RigRun wheel_jump_in_sim(double jump_rad_s, double limit_rad_s) {
  world::sim::WorldOptions o = world::sim::load_world_options(std::string(DOCK6D_SOURCE_DIR) +
                                                              "/missions/worlds/default.yaml");
  o.seed = 1;
  auto w = world::sim::SimWorld::create(o);
  SafetyLimits limits;
  limits.rig_max_speed_rad_s = limit_rad_s;
  SafetyEnvelope env(*w, limits);
  RigRun r;
  env.wheel_speed();  // the first reading: the prediction starts from it
  env.command_wheel_speed(jump_rad_s);
  while (w->now() < 1.0) {
    env.wait(0.02);
    env.wheel_speed();  // a skill reads the wheel every tick
    env.joint_positions();
    r.true_peak_rad_s = std::max(r.true_peak_rad_s, std::abs(w->truth().rig_rate_rad_s));
    r.predicted_peak_rad_s =
        std::max(r.predicted_peak_rad_s, std::abs(env.predicted_rig_speed_rad_s()));
    if (env.stopped() && !r.stopped) {
      r.stopped = true;
      r.reason = env.stop_reason();
    }
  }
  return r;
}

TEST(RigSpeedGuard, FiresWhenTheTrueRigSpeedPassesItsLimit) {
  const RigRun r = wheel_jump_in_sim(28, 0.08);
  ASSERT_TRUE(r.stopped);
  EXPECT_EQ(r.reason.rfind("rig_speed:", 0), 0u) << r.reason;
  // Not a false alarm: the rig itself did turn faster than the limit.
  EXPECT_GT(r.true_peak_rad_s, 0.08);
  // The prediction (default inertia and friction) is within a third of the truth.
  EXPECT_NEAR(r.predicted_peak_rad_s, r.true_peak_rad_s, r.true_peak_rad_s / 3)
      << "predicted " << r.predicted_peak_rad_s << " true " << r.true_peak_rad_s;
}

TEST(RigSpeedGuard, StaysQuietWhileTheRigTurnsWithinItsLimit) {
  // The same jump under the default limit (0.2 rad/s): no stop, and truth
  // agrees that the rig stayed within it.
  const RigRun r = wheel_jump_in_sim(28, SafetyLimits{}.rig_max_speed_rad_s);
  EXPECT_FALSE(r.stopped) << r.reason;
  EXPECT_LT(r.true_peak_rad_s, SafetyLimits{}.rig_max_speed_rad_s);
  EXPECT_GT(r.true_peak_rad_s, 0.02);  // the jump did turn the rig
  // A small step under a tight limit: quiet too.
  const RigRun small = wheel_jump_in_sim(5, 0.08);
  EXPECT_FALSE(small.stopped) << small.reason;
  EXPECT_LT(small.true_peak_rad_s, 0.08);
}

// The robot's limits from its hardware file's `safety:` key, under the
// mission's; a name that is no limit is an error at its key.
TEST(SafetyLimitsFromHardware, TheHardwareFileSetsLimitsByNameAndChecksThem) {
  const std::string data = std::string(DOCK6D_SOURCE_DIR) + "/world/data";
  const std::string head =
      "hardware:\n"
      "  chain: arm_2modules.yaml\n"
      "  camera: {width_px: 640, height_px: 480, fx: 500, cx: 320, cy: 240}\n";
  const auto spec = world::hardware::parse_hardware_file(
      head + "  safety: {rig_max_speed_rad_s: 0.12, watchdog_s: 0.5}\n", "hw.yaml", data);
  ASSERT_EQ(spec.safety.size(), 2u);
  const SafetyLimits l = with_named_limits({}, spec.safety);
  EXPECT_DOUBLE_EQ(l.rig_max_speed_rad_s, 0.12);
  EXPECT_DOUBLE_EQ(l.watchdog_s, 0.5);
  EXPECT_DOUBLE_EQ(l.contact_hold_s, SafetyLimits{}.contact_hold_s);  // the rest: defaults
  const auto bad = world::hardware::parse_hardware_file(
      head + "  safety: {rig_max_sped_rad_s: 0.12}\n", "hw.yaml", data);
  try {
    with_named_limits({}, bad.safety);
    FAIL() << "an unknown limit was accepted";
  } catch (const world::io::YamlError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("hw.yaml:4:12: unknown safety limit 'rig_max_sped_rad_s'", 0), 0u) << what;
    EXPECT_NE(what.find("did you mean 'rig_max_speed_rad_s'?"), std::string::npos) << what;
  }
  EXPECT_THROW(world::hardware::parse_hardware_file(head + "  safety: {rig_max_speed_rad_s: -1}\n",
                                                    "hw.yaml", data),
               world::io::YamlError);
}

// The envelope limits the robot file sets guard a run there: the rig-speed
// guard fires at the hardware file's tighter limit and not at the default.
TEST(SafetyLimitsFromHardware, AHardwareLimitIsTheOneTheGuardUses) {
  const std::string data = std::string(DOCK6D_SOURCE_DIR) + "/world/data";
  const auto spec = world::hardware::parse_hardware_file(
      "hardware:\n"
      "  chain: arm_2modules.yaml\n"
      "  camera: {width_px: 640, height_px: 480, fx: 500, cx: 320, cy: 240}\n"
      "  safety: {rig_max_speed_rad_s: 0.005}\n",
      "hw.yaml", data);
  FakeRobot strict_robot, loose_robot;
  SafetyEnvelope strict(strict_robot, with_named_limits({}, spec.safety));
  SafetyEnvelope loose(loose_robot, {});
  for (SafetyEnvelope* e : {&strict, &loose}) {
    e->wheel_speed();
    e->command_wheel_speed(2.0);  // the fake wheel follows at once: 2.6e-3 / 0.5 * 2 = 0.0104 rad/s
    e->wait(0.02);
    e->wheel_speed();
  }
  EXPECT_TRUE(strict.stopped());
  EXPECT_EQ(strict.stop_reason().rfind("rig_speed:", 0), 0u) << strict.stop_reason();
  EXPECT_FALSE(loose.stopped());
}

}  // namespace
}  // namespace dock6d::tools
