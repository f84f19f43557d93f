// The generic leaves (wait, set, increment, check, log, fail), the leaf base
// classes (stateful and async actions) and the typed, scoped blackboard.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "executive/loader.hpp"
#include "tests/executive/exec_test_nodes.hpp"

namespace dock6d::exec::test {

// A project type stored on the blackboard, as skills store poses.
struct PlanarPose {
  double x = 0, y = 0, yaw = 0;
};

}  // namespace dock6d::exec::test

template <>
struct dock6d::exec::ValueTraits<dock6d::exec::test::PlanarPose> {
  static constexpr std::string_view name = "planar_pose";
  static std::string format(const test::PlanarPose& p) {
    return "(" + format_double(p.x) + ", " + format_double(p.y) + ", " + format_double(p.yaw) + ")";
  }
};

namespace dock6d::exec::test {
namespace {

std::string mission(const std::string& tree, const std::string& bb = "{}") {
  return "mission: t\ntick_period_s: 0.1\nmax_time_s: 10\nblackboard: " + bb + "\ntree:\n" + tree;
}

TEST(Wait, RunsForItsDurationOfMissionTime) {
  auto h = make_harness();
  const RunResult r = h->run_text(mission("  wait: {duration_s: 0.3}\n"));
  EXPECT_EQ(r.status, Status::kSuccess);
  EXPECT_DOUBLE_EQ(r.sim_time_s, 0.3);
  EXPECT_EQ(r.ticks, 4);
}

TEST(SetAndCheck, WriteAndCompareTypedValues) {
  auto h = make_harness();
  const RunResult r = h->run_text(mission(R"(  sequence:
    - set: {key: name, value: dock}
    - set: {key: gain, value: 0.25}
    - set: {key: copy, value: "{n}"}
    - increment: {key: counter, by: 2}
    - increment: {key: counter}
    - check: {key: "{name}", op: eq, value: dock}
    - check: {key: "{gain}", op: lt, value: 1}
    - check: {key: "{copy}", op: ge, value: 4.5}
    - check: {key: "{counter}", op: eq, value: 3}
    - check: {key: "{name}", op: exists}
)",
                                          "{n: 5}"));
  EXPECT_EQ(r.status, Status::kSuccess) << r.reason.message;
  EXPECT_EQ(*h->tree().blackboard().get_if<int>("copy"), 5);
  EXPECT_DOUBLE_EQ(*h->tree().blackboard().get_if<double>("gain"), 0.25);
}

TEST(Check, FailsWithCheckFailedAndSaysWhy) {
  auto h = make_harness();
  const RunResult r =
      h->run_text(mission("  check: {key: \"{battery}\", op: gt, value: 0.2}\n", "{battery: 0.1}"));
  EXPECT_EQ(r.reason.code, "check_failed");
  EXPECT_EQ(r.reason.message, "battery = 0.1, expected gt 0.2");
}

TEST(Check, ComparingDifferentTypesFailsWithBlackboardType) {
  auto h = make_harness();
  const RunResult r =
      h->run_text(mission("  check: {key: \"{mode}\", op: eq, value: 3}\n", "{mode: fast}"));
  EXPECT_EQ(r.reason.code, "blackboard_type");
}

TEST(Fail, FailsWithTheGivenReason) {
  auto h = make_harness();
  const RunResult r = h->run_text(mission("  fail: {code: dock_miss, message: latch open}\n"));
  EXPECT_EQ(r.reason.code, "dock_miss");
  EXPECT_EQ(r.reason.message, "latch open");
  EXPECT_EQ(r.reason.node, "/fail");
}

TEST(Log, InterpolatesBlackboardValues) {
  auto h = make_harness();
  std::vector<std::string> logged;
  auto loaded = load_mission_text(
      mission("  log: {level: warn, message: \"tag {tag} at {gain}, {missing}\"}\n",
              "{tag: 3, gain: 0.5}"),
      "t.yaml", h->registry());
  ASSERT_TRUE(loaded.ok()) << loaded.report();
  loaded.tree->context().set_log([&](std::string_view level, const Node& n, std::string_view m) {
    logged.push_back(std::string(level) + " " + n.path() + " " + std::string(m));
  });
  EXPECT_EQ(run_simulated(*loaded.tree).status, Status::kSuccess);
  EXPECT_EQ(logged, (Lines{"warn /log tag 3 at 0.5, {missing}"}));
}

TEST(MissionTime, ARunThatDoesNotFinishFailsWithMissionTimeout) {
  auto h = make_harness();
  const RunResult r = h->run_text(
      "mission: t\ntick_period_s: 0.5\nmax_time_s: 2\ntree: {wait: {duration_s: 100}}\n");
  EXPECT_EQ(r.reason.code, "mission_timeout");
  EXPECT_DOUBLE_EQ(r.sim_time_s, 2.0);
  EXPECT_EQ(h->trace().lines().back(), "/wait HALTED");
}

// A stateful action recording its life cycle.
struct Life {
  int starts = 0, runnings = 0, halts = 0;
};

class Counted final : public StatefulActionNode {
 public:
  Counted(NodeArgs& a, Life* life) : StatefulActionNode(a), life_(life) {}

 private:
  Status on_start() override {
    ++life_->starts;
    return Status::kRunning;
  }
  Status on_running() override {
    ++life_->runnings;
    return elapsed() >= 1.0 ? Status::kSuccess : Status::kRunning;
  }
  void on_halted() override { ++life_->halts; }
  Life* life_;
};

TEST(StatefulAction, StartRunningAndHaltedExactlyOnce) {
  Life life;
  Registry r;
  register_builtin_nodes(r);
  r.add(NodeType("counted", NodeKind::kAction, "test").make<Counted>(&life));
  auto loaded = load_mission_text(mission("  timeout: {timeout_s: 0.35, child: {counted: {}}}\n"),
                                  "t.yaml", r);
  ASSERT_TRUE(loaded.ok()) << loaded.report();
  Tree& tree = *loaded.tree;
  const RunResult res = run_simulated(tree);
  EXPECT_EQ(res.reason.code, "timeout");
  EXPECT_EQ(life.starts, 1);
  EXPECT_EQ(life.runnings, 3);
  EXPECT_EQ(life.halts, 1);
  tree.halt();  // not RUNNING any more: nobody is told again
  tree.halt();
  EXPECT_EQ(life.halts, 1);
}

TEST(StatefulAction, HaltingARunningTreeTellsEachRunningNodeOnce) {
  Life life;
  Registry r;
  register_builtin_nodes(r);
  r.add(NodeType("counted", NodeKind::kAction, "test").make<Counted>(&life));
  auto loaded = load_mission_text(
      mission(
          "  parallel: [counted: {}, sequence: [counted: {}], retry: {child: {counted: {}}}]\n"),
      "t.yaml", r);
  ASSERT_TRUE(loaded.ok()) << loaded.report();
  EXPECT_EQ(loaded.tree->tick(), Status::kRunning);
  loaded.tree->halt();
  loaded.tree->halt();
  EXPECT_EQ(life.starts, 3);
  EXPECT_EQ(life.halts, 3);
  EXPECT_EQ(loaded.tree->root().status(), Status::kIdle);
}

// An async action that computes on a worker thread until told to stop.
struct AsyncLog {
  std::atomic<int> computed{0}, cancelled{0}, stopped_early{0};
  std::thread::id worker;
};

class Crunch final : public AsyncActionNode {
 public:
  Crunch(NodeArgs& a, AsyncLog* log)
      : AsyncActionNode(a),
        log_(log),
        forever_(a.literal<bool>("forever")),
        out_(a.output<int>("out")) {}

 private:
  Status compute(std::stop_token stop) override {
    log_->worker = std::this_thread::get_id();
    while (forever_) {
      if (stop.stop_requested()) {
        ++log_->stopped_early;
        return Status::kFailure;
      }
      std::this_thread::yield();
    }
    result_ = 42;
    ++log_->computed;
    return Status::kSuccess;
  }
  Status finish(Status s) override {
    out_.set(result_);
    return s;
  }
  void on_cancelled() override { ++log_->cancelled; }
  AsyncLog* log_;
  bool forever_;
  Output<int> out_;
  int result_ = 0;
};

Registry async_registry(AsyncLog* log) {
  Registry r;
  register_builtin_nodes(r);
  r.add(NodeType("crunch", NodeKind::kAction, "test")
            .input<bool>("forever", false, "never finish by itself")
            .output<int>("out", "result")
            .make<Crunch>(log));
  return r;
}

TEST(AsyncAction, ComputesOffTheTickThreadAndWritesItsOutput) {
  AsyncLog log;
  const Registry r = async_registry(&log);
  auto loaded = load_mission_text(mission("  crunch: {out: answer}\n"), "t.yaml", r);
  ASSERT_TRUE(loaded.ok()) << loaded.report();
  const RunResult res = run_simulated(*loaded.tree);
  EXPECT_EQ(res.status, Status::kSuccess);
  EXPECT_EQ(res.ticks, 2);  // simulated clock: the second tick waits for the result
  EXPECT_NE(log.worker, std::this_thread::get_id());
  EXPECT_EQ(*loaded.tree->blackboard().get_if<int>("answer"), 42);
}

TEST(AsyncAction, HaltCancelsTheComputation) {
  AsyncLog log;
  const Registry r = async_registry(&log);
  auto loaded = load_mission_text(mission("  crunch: {forever: true, out: answer}\n"), "t.yaml", r);
  ASSERT_TRUE(loaded.ok()) << loaded.report();
  WallClock wall;
  loaded.tree->set_clock(&wall);
  EXPECT_EQ(loaded.tree->tick(), Status::kRunning);
  EXPECT_EQ(loaded.tree->tick(), Status::kRunning);  // wall clock: polls, never waits
  loaded.tree->halt();
  EXPECT_EQ(log.stopped_early, 1);
  EXPECT_EQ(log.cancelled, 1);
  EXPECT_EQ(log.computed, 0);
  EXPECT_FALSE(loaded.tree->blackboard().contains("answer"));
}

TEST(Blackboard, KeepsTypesAndConvertsOnlyIntToDouble) {
  Blackboard bb;
  bb.set("n", 3);
  bb.set("name", std::string("dock"));
  EXPECT_EQ(bb.get<int>("n"), 3);
  EXPECT_THROW(bb.set("n", std::string("x")), NodeFailure);
  try {
    bb.get<double>("name");
    FAIL();
  } catch (const NodeFailure& f) {
    EXPECT_EQ(f.code(), "blackboard_type");
    EXPECT_EQ(f.message(), "blackboard entry 'name' holds string, not double");
  }
  EXPECT_EQ(bb.get_if<double>("n"), nullptr);
  Input<double> in = Input<double>::reference(bb, "n");
  EXPECT_DOUBLE_EQ(in.get(), 3.0);
  try {
    Input<int>::reference(bb, "nothing").get();
    FAIL();
  } catch (const NodeFailure& f) {
    EXPECT_EQ(f.code(), "blackboard_missing");
  }
}

TEST(Blackboard, RemappedNamesAliasTheOuterEntry) {
  Blackboard outer;
  Blackboard inner(&outer);
  inner.remap("target", outer, "dock_target");
  inner.set("target", 5);
  EXPECT_EQ(outer.get<int>("dock_target"), 5);
  inner.set("local", 1);
  EXPECT_FALSE(outer.contains("local"));
  EXPECT_EQ(inner.keys(), (std::vector<std::string>{"local", "target"}));
  inner.record_failure({"dock_miss", "m", "/x"});
  EXPECT_EQ(outer.get<std::string>("failure_code"), "dock_miss");
  EXPECT_EQ(inner.get<std::string>("failure_code"), "dock_miss");
}

TEST(Blackboard, StoresProjectTypesWithTheirNames) {
  Blackboard bb;
  bb.set("pose", PlanarPose{1, 2, 0.5});
  EXPECT_EQ(bb.find("pose")->type->name, "planar_pose");
  EXPECT_EQ(bb.find("pose")->format(), "(1, 2, 0.5)");
  Output<PlanarPose> out(bb, "pose");
  out.set(PlanarPose{3, 4, 0});
  EXPECT_DOUBLE_EQ(bb.get<PlanarPose>("pose").x, 3);
  EXPECT_THROW(Output<int>(bb, "pose").set(1), NodeFailure);
}

class UsesPose final : public SyncActionNode {
 public:
  explicit UsesPose(NodeArgs& a) : SyncActionNode(a), pose_(a.input<PlanarPose>("pose")) {}

 private:
  Status run() override {
    return pose_.get().x > 0 ? Status::kSuccess : fail("bad_pose", "x <= 0");
  }
  Input<PlanarPose> pose_;
};

TEST(ProjectTypes, AreOnlyReferencesAndTypeCheckedAtLoad) {
  Registry r;
  register_builtin_nodes(r);
  r.add(NodeType("use_pose", NodeKind::kAction, "test")
            .input<PlanarPose>("pose", "a pose")
            .make<UsesPose>());
  auto lit = load_mission_text(mission("  use_pose: {pose: [1, 2, 3]}\n"), "t.yaml", r);
  ASSERT_EQ(lit.diagnostics.size(), 1u);
  EXPECT_EQ(lit.diagnostics[0].to_string(),
            "t.yaml:6:20: parameter 'pose' of 'use_pose' has type planar_pose, which cannot be "
            "written literally (expected a \"{reference}\")");
  auto wrong = load_mission_text(mission("  use_pose: {pose: \"{n}\"}\n", "{n: 3}"), "t.yaml", r);
  ASSERT_EQ(wrong.diagnostics.size(), 1u);
  EXPECT_EQ(wrong.diagnostics[0].message,
            "reference '{n}' is an int entry, but 'pose' of 'use_pose' is planar_pose (expected a "
            "planar_pose entry)");
  auto ok = load_mission_text(mission("  use_pose: {pose: \"{p}\"}\n"), "t.yaml", r);
  EXPECT_FALSE(ok.ok());  // nothing provides p
}

}  // namespace
}  // namespace dock6d::exec::test
