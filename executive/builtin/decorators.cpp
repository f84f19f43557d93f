// Decorators: retry, repeat, timeout, delay, run_once,
// keep_running_until_failure, inverter, force_success, force_failure,
// recover, and subtree (an included mission file in its own blackboard scope).
#include <fmt/format.h>

#include "executive/builtin_nodes.hpp"

namespace dock6d::exec {
namespace {

// A decorator that hands its child's tick on: tick_child() ticks the child
// and returns what it returned, halting it once it has ended (a FAILURE
// with the child's reason).
class PassOn : public Node {
 public:
  using Node::Node;

 protected:
  Status tick_child() {
    const Status s = children_[0]->tick();
    if (is_done(s)) {
      halt_children();
      if (s == Status::kFailure) return fail(children_[0]->failure());
    }
    return s;
  }
};

// Re-runs the child while it ends in kAgain (from the next tick), up to
// `runs` (a parameter's name) runs in all; the other outcome ends it at once.
// retry (kAgain = FAILURE): up to `attempts` runs, failing with the last
// reason; repeat (kAgain = SUCCESS): `times` successful runs, failing at
// once on FAILURE.
// Like every node here it ticks its child at most once per tick, so a
// tick's work is bounded by the size of the tree, however decorators nest.
template <Status kAgain>
class Rerun final : public Node {
 public:
  Rerun(NodeArgs& a, const char* runs) : Node(a), runs_(a.literal<int>(runs)) {}

 private:
  Status on_tick() override {
    Node& c = *children_[0];
    const Status s = c.tick();
    if (s == Status::kRunning) return s;
    if (s != kAgain || ++done_ >= runs_) {
      FailureReason r = c.failure();
      reset();
      return s == Status::kFailure ? fail(r) : s;
    }
    c.halt();
    return Status::kRunning;
  }
  void on_halt() override { reset(); }
  bool may_run() const override { return runs_ > 1 || Node::may_run(); }
  void reset() {
    halt_children();
    done_ = 0;
  }
  int runs_;
  int done_ = 0;
};

using Retry = Rerun<Status::kFailure>;
using Repeat = Rerun<Status::kSuccess>;

// Fails with "timeout" (and halts the child) once timeout_s of the tree's clock have passed.
class Timeout final : public PassOn {
 public:
  explicit Timeout(NodeArgs& a) : PassOn(a), timeout_s_(a.input<double>("timeout_s")) {}

 private:
  Status on_tick() override {
    if (status() != Status::kRunning) {
      start_s_ = now_s();
      limit_s_ = timeout_s_.get();
    } else if (now_s() - start_s_ >= limit_s_ - 1e-9) {
      halt_children();
      return fail(codes::kTimeout, fmt::format("{} did not finish within {} s",
                                               children_[0]->label(), format_double(limit_s_)));
    }
    return tick_child();
  }
  Input<double> timeout_s_;
  double start_s_ = 0.0;
  double limit_s_ = 0.0;
};

// RUNNING for delay_s of the tree's clock from its start, then ticks the
// child (in the tick the delay ends) and returns what it returns.
class Delay final : public PassOn {
 public:
  explicit Delay(NodeArgs& a) : PassOn(a), delay_s_(a.input<double>("delay_s")) {}
  bool may_run() const override { return true; }

 private:
  Status on_tick() override {
    if (status() != Status::kRunning) {
      start_s_ = now_s();
      limit_s_ = delay_s_.get();
      waiting_ = true;
    }
    if (waiting_) {
      if (now_s() - start_s_ < limit_s_ - 1e-9) return Status::kRunning;
      waiting_ = false;
    }
    return tick_child();
  }
  Input<double> delay_s_;
  double start_s_ = 0.0;
  double limit_s_ = 0.0;
  bool waiting_ = false;
};

// Ticks the child until it has finished once; from then on it does not
// tick it again and returns SUCCESS (then_skip, dock6d has no SKIPPED
// status) or the child's first outcome and reason.
class RunOnce final : public Node {
 public:
  explicit RunOnce(NodeArgs& a) : Node(a), then_skip_(a.literal<bool>("then_skip")) {}

 private:
  Status on_tick() override {
    if (done_) {
      if (then_skip_ || outcome_ == Status::kSuccess) return Status::kSuccess;
      return fail(reason_);
    }
    Node& c = *children_[0];
    const Status s = c.tick();
    if (s == Status::kRunning) return s;
    done_ = true;
    outcome_ = s;
    reason_ = c.failure();
    halt_children();
    return s == Status::kFailure ? fail(reason_) : s;
  }
  bool then_skip_;
  bool done_ = false;
  Status outcome_ = Status::kIdle;
  FailureReason reason_;
};

// Runs the child again (from the next tick) after each SUCCESS; FAILURE
// with the child's reason when it fails.
class KeepRunningUntilFailure final : public Node {
 public:
  using Node::Node;
  bool may_run() const override { return true; }

 private:
  Status on_tick() override {
    Node& c = *children_[0];
    const Status s = c.tick();
    if (s == Status::kFailure) {
      FailureReason r = c.failure();
      halt_children();
      return fail(r);
    }
    if (s == Status::kSuccess) c.halt();
    return Status::kRunning;
  }
};

enum class Map { kInvert, kForceSuccess, kForceFailure };

template <Map M>
class Mapper final : public Node {
 public:
  using Node::Node;

 private:
  Status on_tick() override {
    Node& c = *children_[0];
    const Status s = c.tick();
    if (s == Status::kRunning) return s;
    c.halt();
    if constexpr (M == Map::kInvert) {
      if (s == Status::kFailure) return Status::kSuccess;
      return fail(codes::kInverted, c.label() + " succeeded");
    } else if constexpr (M == Map::kForceSuccess) {
      return Status::kSuccess;
    } else {
      if (s == Status::kFailure) return fail(c.failure());
      return fail(codes::kForcedFailure, c.label() + " succeeded, forced to FAILURE");
    }
  }
};

// Runs `child`; when it fails with a code that has a recovery subtree (or
// any code, if there is a `failure` recovery), runs the recovery and then
// the child again (each from the next tick), at most `attempts` recoveries per run. Fails with the
// last reason when recoveries run out, a recovery fails or none applies.
class Recover final : public Node {
 public:
  explicit Recover(NodeArgs& a)
      : Node(a), codes_(a.child_names), attempts_(a.literal<int>("attempts")) {}

 private:
  static constexpr std::size_t kMain = 0;
  std::size_t recovery_for(const std::string& code) const {
    std::size_t any = kMain;
    for (std::size_t i = 1; i < codes_.size(); ++i) {
      if (codes_[i] == code) return i;
      if (codes_[i] == "failure") any = i;
    }
    return any;
  }
  // One child tick per tick: a switch between the child and a recovery
  // returns RUNNING and the next tick goes on.
  Status on_tick() override {
    Node& n = *children_[phase_];
    const Status s = n.tick();
    if (s == Status::kRunning) return s;
    if (phase_ == kMain) {
      if (s == Status::kSuccess) return reset(), s;
      const std::size_t r = recovery_for(n.failure().code);
      if (r == kMain || used_ >= attempts_) {
        FailureReason reason = n.failure();
        reset();
        return fail(reason);
      }
      n.halt();
      ++used_;
      phase_ = r;
      return Status::kRunning;
    }
    if (s == Status::kFailure) {
      FailureReason reason = n.failure();
      reset();
      return fail(reason);
    }
    n.halt();
    phase_ = kMain;
    return Status::kRunning;
  }
  void on_halt() override { reset(); }
  bool may_run() const override { return attempts_ > 0 || Node::may_run(); }
  void reset() {
    halt_children();
    phase_ = kMain;
    used_ = 0;
  }
  std::vector<std::string> codes_;
  int attempts_;
  std::size_t phase_ = kMain;
  int used_ = 0;
};

// The root of an included mission file; owns that file's blackboard scope.
class Subtree final : public PassOn {
 public:
  explicit Subtree(NodeArgs& a) : PassOn(a), scope_(std::move(a.scope)) {}
  ~Subtree() override { children_.clear(); }  // inner nodes go before their scope

 private:
  Status on_tick() override { return tick_child(); }
  std::unique_ptr<Blackboard> scope_;
};

}  // namespace

void register_decorator_nodes(Registry& r) {
  r.add(NodeType("retry", NodeKind::kDecorator,
                 "Re-runs the child (from the next tick) after a FAILURE")
            .input<int>("attempts", 3, "runs in all before failing with the last reason")
            .at_least(1)
            .make<Retry>("attempts"));
  r.add(NodeType("repeat", NodeKind::kDecorator,
                 "Runs the child several times (one run after the other, from the next tick); "
                 "fails at once on FAILURE")
            .input<int>("times", "successful runs needed")
            .at_least(1)
            .make<Repeat>("times"));
  r.add(NodeType("timeout", NodeKind::kDecorator,
                 "Fails with code timeout (halting the child) after timeout_s of mission time")
            .input<double>("timeout_s", "seconds of the tree's clock")
            .greater_than(0)
            .returns({std::string(codes::kTimeout)})
            .make<Timeout>());
  r.add(NodeType("delay", NodeKind::kDecorator,
                 "RUNNING for delay_s of mission time, then runs the child")
            .input<double>("delay_s", "seconds of the tree's clock before the child starts")
            .at_least(0)
            .make<Delay>());
  r.add(NodeType("run_once", NodeKind::kDecorator,
                 "Runs the child until it finishes once; later ticks do not tick it")
            .input<bool>("then_skip", true,
                         "true: later ticks return SUCCESS; false: the child's first outcome")
            .make<RunOnce>());
  r.add(NodeType("keep_running_until_failure", NodeKind::kDecorator,
                 "Re-runs the child (from the next tick) after each SUCCESS; FAILURE when it fails")
            .make<KeepRunningUntilFailure>());
  r.add(NodeType("inverter", NodeKind::kDecorator,
                 "SUCCESS <-> FAILURE (code inverted); RUNNING unchanged")
            .returns({std::string(codes::kInverted)})
            .make<Mapper<Map::kInvert>>());
  r.add(NodeType("force_success", NodeKind::kDecorator, "Turns the child's FAILURE into SUCCESS")
            .make<Mapper<Map::kForceSuccess>>());
  r.add(NodeType("force_failure", NodeKind::kDecorator,
                 "Turns the child's SUCCESS into FAILURE (code forced_failure)")
            .returns({std::string(codes::kForcedFailure)})
            .make<Mapper<Map::kForceFailure>>());
  r.add(NodeType("recover", NodeKind::kDecorator,
                 "On a failure code listed under on:, runs that recovery subtree then the child "
                 "again")
            .input<int>("attempts", 3, "recoveries per run before failing with the last reason")
            .at_least(0)
            .shape(Shape::kRecover)
            .make<Recover>());
  r.add(NodeType("subtree", NodeKind::kDecorator,
                 "Includes another mission file with its own blackboard scope")
            .input<std::string>("file", "mission file, relative to the including file")
            .shape(Shape::kSubtree)
            .make<Subtree>());
}

}  // namespace dock6d::exec
