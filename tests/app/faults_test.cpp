// Fault files and the faulty robot: what the skills see when hardware fails.
// One test a kind (it does what it says, at the time it says) at the Robot
// interface, over a fake robot; the world-side kinds over the ODE world.
#include "app/faults.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/core.hpp>
#include <set>

#include "executive/builtin_nodes.hpp"
#include "executive/loader.hpp"
#include "world/sim/sim_world.hpp"
#include "world/sim/world_options.hpp"

namespace dock6d::tools {
namespace {

// Joints go where they are told at once, the wheel runs at its command, the
// camera sends a new frame at every call whose pixels are its sequence.
class FakeRobot : public world::Robot, public world::GroundTruth {
 public:
  FakeRobot() {
    for (int m = 0; m < 2; ++m) {
      world::model::ModuleSpec module;
      module.joints.resize(3);
      module.links.resize(4);
      chain_.modules.push_back(module);
      chain_.connections.push_back(world::model::Pose::Identity());
    }
  }
  double t = 0;
  int latches = 0;
  double wheel = 0;
  std::uint64_t sequence = 0;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  world::model::Chain chain_;
  double now() const override { return t; }
  void wait(double dt) override { t += dt; }
  Eigen::VectorXd joint_positions() const override { return q; }
  void command_joints(const Eigen::VectorXd& target, double) override { q = target; }
  double wheel_speed() const override { return wheel; }
  void command_wheel_speed(double v) override { wheel = v; }
  std::optional<world::CameraFrame> camera_frame() override {
    ++sequence;
    return world::CameraFrame{
        t, sequence, cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(double(100 + sequence % 50)))};
  }
  world::CameraIntrinsics camera_intrinsics() const override { return {}; }
  void command_latch(bool l) override { latches += l; }
  world::DockStatus dock_status() const override { return {}; }
  const world::model::Chain& chain() const override { return chain_; }
  bool aggregate_latched_module(std::string*) override { return false; }
  world::TruthSnapshot truth() const override { return {}; }
};

FaultPlan plan(const std::string& faults) {
  return parse_fault_plan("faults:\n" + faults, "f.yaml");
}

std::string error_of(const std::string& faults) {
  try {
    plan(faults);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no error";
}

// Waits to time t_s in 10 ms steps.
void wait_until(FaultyRobot& r, FakeRobot& inner, double t_s) {
  while (inner.t + 1e-9 < t_s) r.wait(0.01);
}

// A FaultyRobot with a plan over the fixture's FakeRobot `inner`.
class FaultyRobotOverFake : public ::testing::Test {
 protected:
  FaultyRobot& faulty(const std::string& faults) {
    plan_ = plan(faults);
    return robot_.emplace(inner, inner, plan_);
  }
  FakeRobot inner;

 private:
  FaultPlan plan_;
  std::optional<FaultyRobot> robot_;
};
using FaultTriggersOverFake = FaultyRobotOverFake;

// The arm sent to 0.1 rad on every joint, then at 1.05 s (just after a
// fault that starts at 1 s) sent on to 0.3 rad.
void move_into_fault(FaultyRobot& r, FakeRobot& inner) {
  r.command_joints(Eigen::VectorXd::Constant(6, 0.1), 1.0);
  wait_until(r, inner, 1.05);
  r.command_joints(Eigen::VectorXd::Constant(6, 0.3), 1.0);
}

TEST(FaultPlan, TheMatrixCoversEveryKindAndTrigger) {
  std::set<std::string> kinds, triggers;
  std::vector<Fault> faults;
  for (const auto& e : std::filesystem::directory_iterator(std::string(DOCK6D_SOURCE_DIR) +
                                                           "/missions/faults/matrix")) {
    const FaultPlan p = load_fault_plan(e.path().string());
    faults.insert(faults.end(), p.faults.begin(), p.faults.end());
  }
  for (const auto& f : faults) {
    kinds.insert(f.type);
    if (!f.during.empty()) triggers.insert("during");
    if (f.repeat_every_s > 0) triggers.insert("repeat_every_s");
    if (f.on_attempt > 0) triggers.insert("on_attempt");
    if (f.attempts > 0) triggers.insert("attempts");
    if (!f.duration_s) triggers.insert("for good");
    if (f.duration_s && f.start_s > 0) triggers.insert("window");
  }
  for (const auto& [kind, keys] : fault_kinds()) EXPECT_TRUE(kinds.count(kind)) << kind;
  EXPECT_EQ(triggers.size(), 6u);
}

TEST(FaultPlan, ReportsBadKeysWithWhereAndDidYouMean) {
  EXPECT_EQ(error_of("  - {type: camera_blackout, when: 3}\n"),
            "f.yaml:2:29: unknown key 'when' in a camera_blackout fault (expected one of: type, "
            "start_s, at_s, duration_s, repeat_every_s, during)");
  // (missions/README.md shows this one.)
  EXPECT_EQ(error_of("  - {type: wheel_stuck, duraton_s: 3}\n"),
            "f.yaml:2:25: unknown key 'duraton_s' in a wheel_stuck fault (expected one of: type, "
            "start_s, at_s, duration_s, repeat_every_s, during; did you mean 'duration_s'?)");
  // A key of another kind is not this kind's.
  EXPECT_EQ(error_of("  - {type: camera_blackout, joint: 1}\n")
                .rfind("f.yaml:2:29: unknown key 'joint' in a camera_blackout fault", 0),
            0u);
  EXPECT_EQ(error_of("  - {type: latch_failure, count: 1.5}\n"),
            "f.yaml:2:34: 'faults[0].count' is not an integer: '1.5' (expected a whole number)");
  EXPECT_EQ(
      error_of("  - {type: gremlins}\n").rfind("f.yaml:2:12: unknown fault type 'gremlins'", 0),
      0u);
  EXPECT_NE(error_of("  - {type: wheel_stuk}\n").find("did you mean 'wheel_stuck'?)"),
            std::string::npos);
  EXPECT_NE(error_of("  - {type: wheel_saturation}\n").find("missing key"), std::string::npos);
  EXPECT_NE(error_of("  - {type: latch_failure, attempts: 1, start_s: 3}\n").find("not both"),
            std::string::npos);
  const std::string repeat =
      error_of("  - {type: frozen_frame, duration_s: 5, repeat_every_s: 5}\n");
  EXPECT_EQ(repeat.rfind("f.yaml:2:57: 'faults[0].repeat_every_s' is 5 s, not longer than", 0), 0u)
      << repeat;
  EXPECT_THROW(parse_fault_plan("faults: [", "f.yaml"), std::runtime_error);
}

TEST(FaultPlan, DuringMustNameANodeOfTheMissionAndJointsTheArmsOwn) {
  FakeRobot inner;
  const FaultPlan p = plan("  - {type: frozen_frame, during: exectue}\n");
  const FaultPlan good = plan("  - {type: frozen_frame, during: execute}\n");
  try {
    check_fault_plan(p, {"sequence", "execute", "dock"}, inner.chain());
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()),
              "f.yaml:2:5: a frozen_frame fault is during 'exectue', which is no node of the "
              "mission (expected a node type, name or label of its tree; did you mean 'execute'?)");
  }
  EXPECT_NO_THROW(check_fault_plan(good, {"execute"}, inner.chain()));
  EXPECT_THROW(check_fault_plan(plan("  - {type: joint_stall, joint: 6}\n"), {}, inner.chain()),
               std::runtime_error);
  EXPECT_THROW(check_fault_plan(plan("  - {type: module_dead, module: 2}\n"), {}, inner.chain()),
               std::runtime_error);
}

TEST_F(FaultyRobotOverFake, CameraBlackoutForItsWindowAndForGood) {
  FaultyRobot& r = faulty(
      "  - {type: camera_blackout, start_s: 2, duration_s: 1}\n"
      "  - {type: camera_blackout, start_s: 10}\n");
  EXPECT_TRUE(r.camera_frame().has_value());
  inner.t = 2.5;
  EXPECT_FALSE(r.camera_frame().has_value());
  inner.t = 3.5;
  EXPECT_TRUE(r.camera_frame().has_value());
  inner.t = 1000;  // no duration: for good
  EXPECT_FALSE(r.camera_frame().has_value());
}

TEST_F(FaultyRobotOverFake, FrozenFrameRepeatsThePictureWithNewStamps) {
  FaultyRobot& r = faulty("  - {type: frozen_frame, start_s: 1, duration_s: 1}\n");
  inner.t = 1.0;
  const auto first = r.camera_frame();
  const int frozen = first->image.at<cv::Vec3b>(0, 0)[0];
  inner.t = 1.5;
  const auto later = r.camera_frame();
  EXPECT_GT(later->sequence, first->sequence);
  EXPECT_EQ(later->image.at<cv::Vec3b>(0, 0)[0], frozen);
  inner.t = 2.0;
  EXPECT_NE(r.camera_frame()->image.at<cv::Vec3b>(0, 0)[0], frozen);  // live again
}

TEST(FaultyRobot, ImageNoiseBurstHasItsSigmaAndIsSeeded) {
  const FaultPlan p = plan("  - {type: image_noise, start_s: 1, duration_s: 0.5, sigma: 20}\n");
  FakeRobot inner;
  FaultyRobot r(inner, inner, p);
  cv::Scalar mean, sd;
  cv::meanStdDev(r.camera_frame()->image, mean, sd);
  EXPECT_EQ(sd[0], 0.0);  // clean before
  inner.t = 1.2;
  const cv::Mat noisy = r.camera_frame()->image;
  cv::meanStdDev(noisy, mean, sd);
  EXPECT_NEAR(sd[0], 20, 2);
  FakeRobot inner2;
  FaultyRobot r2(inner2, inner2, p);
  r2.camera_frame();
  inner2.t = 1.2;
  EXPECT_EQ(cv::norm(r2.camera_frame()->image, noisy, cv::NORM_INF), 0.0);  // the same noise
  inner.t = 1.6;
  cv::meanStdDev(r.camera_frame()->image, mean, sd);
  EXPECT_EQ(sd[0], 0.0);
}

TEST_F(FaultyRobotOverFake, OcclusionCoversItsRectangleOnly) {
  FaultyRobot& r =
      faulty("  - {type: occlusion, start_s: 1, rect_px: [10, 5, 20, 10], grey: 255}\n");
  EXPECT_NE(r.camera_frame()->image.at<cv::Vec3b>(6, 11)[0], 255);
  inner.t = 1;
  const cv::Mat img = r.camera_frame()->image;
  EXPECT_EQ(img.at<cv::Vec3b>(6, 11)[0], 255);
  EXPECT_EQ(img.at<cv::Vec3b>(14, 29)[2], 255);
  EXPECT_NE(img.at<cv::Vec3b>(15, 29)[0], 255);
  EXPECT_NE(img.at<cv::Vec3b>(6, 30)[0], 255);
}

TEST_F(FaultyRobotOverFake, EncoderOffsetBiasesReadingAndCommandInItsWindow) {
  FaultyRobot& r = faulty("  - {type: encoder_offset, joint: 1, offset_deg: 2, start_s: 1}\n");
  EXPECT_EQ(r.joint_positions()[1], 0.0);
  inner.t = 1;
  EXPECT_NEAR(r.joint_positions()[1], 2 * M_PI / 180, 1e-12);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  q[1] = 0.5;
  r.command_joints(q, 1.0);
  EXPECT_NEAR(inner.q[1], 0.5 - 2 * M_PI / 180, 1e-12);
}

TEST_F(FaultyRobotOverFake, EncoderDriftGrowsWhileItActsAndStays) {
  FaultyRobot& r =
      faulty("  - {type: encoder_drift, joint: 2, drift_rad_s: 0.01, start_s: 1, duration_s: 2}\n");
  wait_until(r, inner, 1.0);
  EXPECT_NEAR(r.joint_positions()[2], 0.0, 1e-12);
  wait_until(r, inner, 2.0);
  EXPECT_NEAR(r.joint_positions()[2], 0.01, 2e-4);
  wait_until(r, inner, 5.0);
  EXPECT_NEAR(r.joint_positions()[2], 0.02, 2e-4);  // the drift stays
  EXPECT_EQ(r.joint_positions()[1], 0.0);
}

TEST_F(FaultyRobotOverFake, JointStallHoldsTheJointWhereItWas) {
  FaultyRobot& r = faulty("  - {type: joint_stall, joint: 0, start_s: 1, duration_s: 1}\n");
  move_into_fault(r, inner);
  EXPECT_DOUBLE_EQ(inner.q[0], 0.1);  // stalled
  EXPECT_DOUBLE_EQ(inner.q[1], 0.3);
  EXPECT_DOUBLE_EQ(r.joint_positions()[0], 0.1);  // its encoder says so
  wait_until(r, inner, 2.05);
  EXPECT_DOUBLE_EQ(inner.q[0], 0.3);  // moving again, to the last command
}

TEST_F(FaultyRobotOverFake, ModuleDeadStopsItsJointsAndTheirReadings) {
  FaultyRobot& r = faulty("  - {type: module_dead, module: 1, start_s: 1}\n");
  move_into_fault(r, inner);
  EXPECT_DOUBLE_EQ(inner.q[2], 0.3);  // module 0 answers
  for (int j = 3; j < 6; ++j) EXPECT_DOUBLE_EQ(inner.q[j], 0.1) << j;
  inner.q[4] = 0.25;  // a load moves it: a dead encoder does not tell
  EXPECT_DOUBLE_EQ(r.joint_positions()[4], 0.1);
  r.command_latch(true);
  EXPECT_EQ(inner.latches, 0);  // the end dock is on the dead module
}

TEST_F(FaultyRobotOverFake, WheelStuckIgnoresAndSaturationClampsCommands) {
  FaultyRobot& r = faulty(
      "  - {type: wheel_stuck, start_s: 5, duration_s: 1}\n"
      "  - {type: wheel_saturation, start_s: 10, max_rad_s: 12}\n");
  inner.t = 5.5;
  r.command_wheel_speed(20);
  EXPECT_EQ(inner.wheel, 0);
  inner.t = 6.5;
  r.command_wheel_speed(20);
  EXPECT_EQ(inner.wheel, 20);
  inner.t = 10;
  r.command_wheel_speed(25);
  EXPECT_EQ(inner.wheel, 12);
  r.command_wheel_speed(8);
  EXPECT_EQ(inner.wheel, 8);
}

TEST(FaultyRobot, LatchFailureCountsCommandsOrDockAttempts) {
  FakeRobot inner;
  {
    const FaultPlan p = plan("  - {type: latch_failure, count: 2}\n");
    FaultyRobot r(inner, inner, p);
    for (int i = 0; i < 3; ++i) r.command_latch(true);
    EXPECT_EQ(inner.latches, 1);  // the first two latch commands did nothing
  }
  inner.latches = 0;
  {
    // A dock attempt is one run of a `dock` node, however many latch
    // commands its capture search makes.
    const FaultPlan p = plan("  - {type: latch_failure, attempts: 1}\n");
    FaultyRobot r(inner, inner, p);
    int dock_node = 0;
    r.node_started(&dock_node, "dock", "dock[7]");
    for (int i = 0; i < 5; ++i) r.command_latch(true);
    r.node_stopped(&dock_node);
    EXPECT_EQ(inner.latches, 0);
    r.node_started(&dock_node, "dock", "dock[7]");
    r.command_latch(true);
    EXPECT_EQ(inner.latches, 1);
    EXPECT_EQ(r.dock_attempts(), 2);
  }
  inner.latches = 0;
  {
    const FaultPlan p = plan("  - {type: latch_failure, on_attempt: 2}\n");
    FaultyRobot r(inner, inner, p);
    int dock_node = 0;
    for (int attempt = 1; attempt <= 3; ++attempt) {
      r.node_started(&dock_node, "dock", "dock[7]");
      r.command_latch(true);
      r.command_latch(true);
      r.node_stopped(&dock_node);
    }
    EXPECT_EQ(inner.latches, 4);  // attempts 1 and 3
  }
}

TEST(FaultyRobot, CommandLatencyDeliversLateInOrderSeeded) {
  const FaultPlan p =
      plan("  - {type: command_latency, start_s: 1, delay_s: 0.1, jitter_s: 0.05, seed: 3}\n");
  FakeRobot inner;
  FaultyRobot r(inner, inner, p);
  r.command_wheel_speed(5);
  EXPECT_EQ(inner.wheel, 5);  // before the window: at once
  wait_until(r, inner, 1.0);
  r.command_wheel_speed(10);
  r.command_wheel_speed(11);
  EXPECT_EQ(inner.wheel, 5);
  r.wait(0.099);
  EXPECT_EQ(inner.wheel, 5);
  double arrived = -1;
  for (int i = 0; i < 100 && inner.wheel != 11; ++i) {
    r.wait(0.001);
    if (inner.wheel == 10 && arrived < 0) arrived = inner.t;
  }
  EXPECT_EQ(inner.wheel, 11);  // in the order given
  EXPECT_GE(inner.t, 1.1 - 1e-9);
  EXPECT_LE(inner.t, 1.15 + 1e-3);
  // The same seed, the same delays.
  FakeRobot inner2;
  FaultyRobot r2(inner2, inner2, p);
  wait_until(r2, inner2, 1.0);
  r2.command_wheel_speed(10);
  r2.command_wheel_speed(11);
  while (inner2.wheel != 11) r2.wait(0.001);
  EXPECT_NEAR(inner2.t, inner.t, 1e-9);
}

TEST_F(FaultyRobotOverFake, SensorLatencyShowsOldReadingsAndFrames) {
  FaultyRobot& r = faulty("  - {type: sensor_latency, start_s: 1, delay_s: 0.2}\n");
  wait_until(r, inner, 1.0);
  inner.q[0] = 0.5;
  inner.wheel = 9;
  r.wait(0.01);
  wait_until(r, inner, 1.15);
  EXPECT_EQ(r.joint_positions()[0], 0.0);
  EXPECT_EQ(r.wheel_speed(), 0.0);
  wait_until(r, inner, 1.25);
  EXPECT_EQ(r.joint_positions()[0], 0.5);
  EXPECT_EQ(r.wheel_speed(), 9.0);
  // A frame taken now arrives 0.2 s later, with its own stamp.
  const double taken = inner.t;
  EXPECT_FALSE(r.camera_frame().has_value());
  r.wait(0.1);
  std::optional<world::CameraFrame> frame;
  while (!(frame = r.camera_frame())) r.wait(0.01);
  EXPECT_NEAR(frame->stamp_s, taken, 1e-9);
  EXPECT_GE(inner.t, taken + 0.2 - 1e-9);
}

TEST_F(FaultTriggersOverFake, DuringANodeCountsFromItsStartAndEndsWithIt) {
  FaultyRobot& r =
      faulty("  - {type: camera_blackout, during: execute, start_s: 0.5, duration_s: 1}\n");
  int node = 0;
  inner.t = 3;
  EXPECT_TRUE(r.camera_frame().has_value());  // execute not running
  r.node_started(&node, "execute", "execute[4]");
  inner.t = 3.2;
  EXPECT_TRUE(r.camera_frame().has_value());
  inner.t = 3.6;
  EXPECT_FALSE(r.camera_frame().has_value());
  inner.t = 4.6;
  EXPECT_TRUE(r.camera_frame().has_value());  // its duration is over
  inner.t = 4.0;
  r.node_stopped(&node);
  EXPECT_TRUE(r.camera_frame().has_value());
  inner.t = 10;
  r.node_started(&node, "execute", "execute[4]");  // again, from its new start
  inner.t = 10.7;
  EXPECT_FALSE(r.camera_frame().has_value());
}

TEST(FaultTriggers, DuringMatchesANodesNameAsWellAsItsType) {
  EXPECT_EQ(node_name("approach[3]"), "approach");
  EXPECT_EQ(node_name("dock"), "dock");
  const FaultPlan p = plan("  - {type: camera_blackout, during: approach}\n");
  FakeRobot inner;
  FaultyRobot r(inner, inner, p);
  int node = 0;
  r.node_started(&node, "execute", "approach[3]");
  EXPECT_FALSE(r.camera_frame().has_value());
  r.node_stopped(&node);
  EXPECT_TRUE(r.camera_frame().has_value());
}

TEST_F(FaultTriggersOverFake, RepeatEverySecondsActsAgainAndAgain) {
  FaultyRobot& r =
      faulty("  - {type: camera_blackout, start_s: 1, duration_s: 0.5, repeat_every_s: 2}\n");
  for (const double t : {0.9, 1.6, 2.9, 3.6, 10.9})
    EXPECT_TRUE((inner.t = t, r.camera_frame().has_value())) << t;
  for (const double t : {1.0, 1.4, 3.0, 3.4, 11.2})
    EXPECT_FALSE((inner.t = t, r.camera_frame().has_value())) << t;
}

TEST(FaultTriggers, StateNamesComeFromAStatesTreeLabel) {
  EXPECT_EQ(state_name("recover[seek]"), "seek");
  EXPECT_EQ(state_name("dock[3]"), "");
  EXPECT_EQ(state_name("dock"), "");
}

// The robot's clock for a tree ticked over the fake robot.
class FakeClock final : public exec::Clock {
 public:
  explicit FakeClock(const FakeRobot& r) : r_(r) {}
  double now_s() const override { return r_.now(); }
  bool deterministic() const override { return true; }

 private:
  const FakeRobot& r_;
};

// When a node of the given label went RUNNING (first time).
class StartTimes final : public exec::TraceSink {
 public:
  explicit StartTimes(const FakeRobot& r) : r_(r) {}
  void on_event(const exec::TraceEvent& e) override {
    if (e.status == exec::Status::kRunning) started.try_emplace(e.node->label(), r_.now());
  }
  std::map<std::string, double> started;

 private:
  const FakeRobot& r_;
};

// A real mission over the faulty robot: a fault `during:` a state of a
// state_machine acts from the moment the state is entered (+ start_s) for
// its duration; one `during:` a node's name acts while that node runs.
TEST(FaultTriggers, DuringAStateOrANamedNodeActsAtItsTimeInARealTree) {
  exec::Registry registry;
  exec::register_builtin_nodes(registry);
  const auto loaded = exec::load_mission_text(
      "mission: states\n"
      "tree:\n"
      "  state_machine:\n"
      "    initial: idle\n"
      "    states:\n"
      "      idle: {tree: {wait: {duration_s: 1.0}}, on: {success: approach}}\n"
      "      approach:\n"
      "        tree:\n"
      "          sequence:\n"
      "            - wait: {duration_s: 2.0}\n"
      "            - wait: {name: settle, duration_s: 1.0}\n"
      "        on: {success: SUCCESS}\n",
      "m.yaml", registry);
  ASSERT_TRUE(loaded.ok()) << loaded.report();
  exec::Tree& tree = *loaded.tree;
  const FaultPlan p = plan(
      "  - {type: camera_blackout, during: approach, start_s: 0.5, duration_s: 1}\n"
      "  - {type: wheel_stuck, during: settle, start_s: 0.2}\n");
  FakeRobot inner;
  FaultyRobot r(inner, inner, p);
  FaultNodeObserver observer(r);
  StartTimes starts(inner);
  tree.context().add_sink(&observer);
  tree.context().add_sink(&starts);
  FakeClock clock(inner);
  tree.set_clock(&clock);
  std::vector<std::pair<double, bool>> camera, wheel;  // t, fault acting
  for (int k = 0; k < 300 && !exec::is_done(tree.tick()); ++k) {
    camera.emplace_back(inner.t, !r.camera_frame().has_value());
    inner.wheel = 0;
    r.command_wheel_speed(5);
    wheel.emplace_back(inner.t, inner.wheel == 0);
    r.wait(0.02);
  }
  tree.context().remove_sink(&observer);
  tree.context().remove_sink(&starts);
  ASSERT_TRUE(starts.started.count("sequence[approach]")) << "the state never ran";
  ASSERT_TRUE(starts.started.count("settle[1]"));
  const double entered = starts.started["sequence[approach]"];
  const double settle = starts.started["settle[1]"];
  EXPECT_NEAR(entered, 1.02, 0.03);  // the next state starts at the next tick
  EXPECT_NEAR(settle, entered + 2.0, 0.03);
  int blackout = 0, stuck = 0;
  for (const auto& [t, acting] : camera) {
    const long tick = std::lround((t - entered) / 0.02);  // ticks since the state began
    const bool due = tick >= 25 && tick < 75;
    EXPECT_EQ(acting, due) << "camera at t = " << t << " (state entered at " << entered << ")";
    blackout += acting;
  }
  for (const auto& [t, acting] : wheel) {
    const bool due = std::lround((t - settle) / 0.02) >= 10;  // for good while settle runs
    EXPECT_EQ(acting, due) << "wheel at t = " << t << " (settle began at " << settle << ")";
    stuck += acting;
  }
  EXPECT_EQ(blackout, 50);  // 1 s of 20 ms ticks
  EXPECT_GT(stuck, 30);
}

TEST(FaultyRobot, ADeadModuleIsNamedAfterTheBussModuleTimeout) {
  const FaultPlan p = plan(
      "  - {type: module_dead, module: 1, start_s: 1, duration_s: 1}\n"
      "  - {type: module_dead, module: 0, start_s: 3}\n");
  FakeRobot inner;
  FaultyRobot r(inner, inner, p);
  r.set_module_timeout_s(1.5);
  wait_until(r, inner, 2.5);
  // Module 1 was silent for 1 s only: not dead.
  EXPECT_FALSE(r.dead_module().has_value());
  wait_until(r, inner, 4.45);
  EXPECT_FALSE(r.dead_module().has_value());
  wait_until(r, inner, 4.52);
  ASSERT_TRUE(r.dead_module().has_value());
  EXPECT_EQ(r.dead_module()->rfind("module 0 has not answered for 1.5", 0), 0u) << *r.dead_module();
}

TEST(FaultPlan, AnExpectationSaysWhatTheFaultsShouldLeadTo) {
  const FaultPlan none = plan("  - {type: wheel_stuck}\n");
  EXPECT_EQ(none.expect.outcome, "");
  EXPECT_FALSE(none.expect.met_by("success", "", 10));
  const FaultPlan docked = parse_fault_plan("faults: [{type: wheel_stuck}]\nexpect: docked\n", "f");
  EXPECT_TRUE(docked.expect.met_by("success", "", 100));
  EXPECT_FALSE(docked.expect.met_by("failure", "timeout", 100));
  EXPECT_EQ(docked.expect.text(), "docked");
  const FaultPlan stop = parse_fault_plan(
      "faults: [{type: wheel_stuck}]\n"
      "expect: {outcome: stopped, reason: [wheel_fault, safety_stop], within_s: 60}\n",
      "f");
  EXPECT_EQ(stop.expect.text(), "stopped: wheel_fault or safety_stop by 60 s");
  EXPECT_TRUE(stop.expect.met_by("failure", "wheel_fault", 59));
  EXPECT_TRUE(stop.expect.met_by("failure", "safety_stop: contact", 20));
  EXPECT_FALSE(stop.expect.met_by("failure", "wheel_fault", 61));  // too late
  EXPECT_FALSE(stop.expect.met_by("failure", "timeout", 20));      // the wrong reason
  EXPECT_FALSE(stop.expect.met_by("success", "", 20));
  EXPECT_FALSE(stop.expect.met_by("failure", "safety_stopped", 20));
  const auto error = [](const std::string& text) {
    try {
      parse_fault_plan("faults: [{type: wheel_stuck}]\n" + text, "f.yaml");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("expect: {outcome: stoped, reason: x}\n").find("f.yaml:2:"), std::string::npos);
  EXPECT_NE(error("expect: {outcome: stoped, reason: x}\n").find("did you mean 'stopped'"),
            std::string::npos)
      << error("expect: {outcome: stoped, reason: x}\n");
  EXPECT_NE(error("expect: {outcome: stopped}\n").find("reason"), std::string::npos);
  EXPECT_NE(error("expect: {outcome: docked, within: 3}\n").find("unknown key"), std::string::npos);
}

TEST(FaultPlan, EveryMatrixFileSaysWhatItShouldLeadTo) {
  for (const auto& e : std::filesystem::directory_iterator(std::string(DOCK6D_SOURCE_DIR) +
                                                           "/missions/faults/matrix")) {
    const FaultPlan p = load_fault_plan(e.path().string());
    EXPECT_FALSE(p.expect.outcome.empty()) << e.path();
  }
}

// The world-side kinds, over the ODE world of the default world file.
class WorldFaults : public ::testing::Test {
 protected:
  std::unique_ptr<world::sim::SimWorld> make_world() {
    world::sim::WorldOptions o = world::sim::load_world_options(std::string(DOCK6D_SOURCE_DIR) +
                                                                "/missions/worlds/default.yaml");
    o.seed = 1;
    return world::sim::SimWorld::create(o);
  }
  // Steps a control tick at a time, applying the world-side faults.
  static void run(FaultyRobot& r, world::sim::SimWorld& w, double until_s) {
    while (w.now() + 1e-9 < until_s) {
      r.apply_to_world(w);
      r.wait(0.02);
    }
  }
};

TEST_F(WorldFaults, RigDisturbanceIsAnAngularImpulseAtItsTime) {
  const FaultPlan p = plan("  - {type: rig_disturbance, start_s: 0.5, impulse_n_m_s: 0.05}\n");
  auto w = make_world();
  FaultyRobot r(*w, *w, p);
  run(r, *w, 0.5);
  const double before = w->angular_momentum_about_pivot();
  run(r, *w, 0.52);
  // The pivot's friction takes a little of it within the tick.
  EXPECT_NEAR(w->angular_momentum_about_pivot() - before, 0.05, 0.01);
  run(r, *w, 0.7);
  EXPECT_LT(std::abs(w->angular_momentum_about_pivot()), 0.06);  // once, not every tick
}

TEST_F(WorldFaults, TargetNudgeMovesTheTargetOnceAtItsTime) {
  const FaultPlan p = plan("  - {type: target_nudge, start_s: 0.3, impulse_n_s: [0, 0.1, 0]}\n");
  auto w = make_world();
  FaultyRobot r(*w, *w, p);
  run(r, *w, 0.28);
  const Eigen::Vector3d at = w->truth().target_dock_in_table.translation();
  run(r, *w, 0.6);
  // Off the dock's centre line, it turns the module as it shoves it.
  EXPECT_GT((w->truth().target_dock_in_table.translation() - at).norm(), 0.002);
}

TEST_F(WorldFaults, JointLimpLetsTheJointSagUnderItsLoad) {
  // The arm's first pitch joint carries the whole arm.
  const FaultPlan p = plan("  - {type: joint_limp, joint: 0, start_s: 0.5, duration_s: 1}\n");
  auto w = make_world();
  FaultyRobot r(*w, *w, p);
  run(r, *w, 0.5);
  const double held = w->true_joint_positions()[0];
  run(r, *w, 1.0);
  const double limp = w->true_joint_positions()[0];
  EXPECT_GT(std::abs(limp - held), 0.05);
  run(r, *w, 3.0);
  EXPECT_LT(std::abs(w->true_joint_positions()[0] - held), 0.02);  // the servo has it again
}

}  // namespace
}  // namespace dock6d::tools
