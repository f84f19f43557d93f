// Control nodes: sequence, sequence_with_memory, reactive_sequence,
// fallback, reactive_fallback, parallel, parallel_all, switch,
// state_machine. Semantics are documented in missions/README.md.
#include <fmt/format.h>

#include "executive/builtin_nodes.hpp"

namespace dock6d::exec {
namespace {

// Sequence (kStop = FAILURE) and fallback (kStop = SUCCESS) share one shape:
// the first child that ends in kStop ends the node (a sequence fails with
// that child's reason, a fallback succeeds); when every child ended the
// other way, the node ends the other way (a sequence succeeds, a fallback
// fails with the last child's reason).
template <Status kStop>
class InOrder : public Node {
 public:
  using Node::Node;

 protected:
  // The node's status once `child` ended in kStop (stopped) or all ended.
  Status finish(std::size_t child, bool stopped) {
    if ((kStop == Status::kSuccess) == stopped) return Status::kSuccess;
    return fail(children_.empty() ? FailureReason{} : children_[child]->failure());
  }
  std::size_t last() const { return children_.empty() ? 0 : children_.size() - 1; }
};

// Ticks children in order, resuming at the RUNNING one. kKeep (the memory
// variant): a stop or a halt keeps the position, so the next run resumes at
// the child that stopped it (the ones before it are not run again); only
// getting through all children starts the next run from the first.
enum class Memory { kRunning, kKeep };

template <Status kStop, Memory kMemory = Memory::kRunning>
class Ordered final : public InOrder<kStop> {
 public:
  using InOrder<kStop>::InOrder;

 private:
  Status on_tick() override {
    const auto& kids = this->children();
    while (current_ < kids.size()) {
      const Status s = kids[current_]->tick();
      if (s == Status::kRunning) return s;
      if (s == kStop) {
        const std::size_t stopped_at = current_;
        this->halt_children();
        if constexpr (kMemory == Memory::kRunning) current_ = 0;
        return this->finish(stopped_at, true);
      }
      ++current_;
    }
    reset();
    return this->finish(this->last(), false);
  }
  void on_halt() override {
    if constexpr (kMemory == Memory::kKeep) {
      this->halt_children();
    } else {
      reset();
    }
  }
  void reset() {
    this->halt_children();
    current_ = 0;
  }
  std::size_t current_ = 0;
};

// Ticks every child from the first each tick; a child going RUNNING halts
// the ones after it.
//
// At most one child may be able to return RUNNING (checked at load time):
// with two, the first restarts every tick after it succeeded (it is ticked
// again from IDLE) and halts the second, so the node never ends.
template <Status kStop>
class Reactive final : public InOrder<kStop> {
 public:
  explicit Reactive(NodeArgs& a) : InOrder<kStop>(a) {
    std::vector<std::string> running;
    for (const auto& c : this->children())
      if (c->may_run()) running.push_back(c->label());
    if (running.size() > 1)
      throw BuildError(fmt::format(
          "'{}' has {} children that can return RUNNING ({}): the first would restart every "
          "tick after it succeeded and halt the next, so the node would never end (expected at "
          "most one such child, with conditions and synchronous actions around it; put "
          "asynchronous steps in a sequence as one child)",
          a.type, running.size(), fmt::join(running, ", ")));
  }

 private:
  Status on_tick() override {
    const auto& kids = this->children();
    for (std::size_t i = 0; i < kids.size(); ++i) {
      const Status s = kids[i]->tick();
      if (s == Status::kRunning) {
        this->halt_children(i + 1);
        return s;
      }
      if (s == kStop) {
        this->halt_children();
        return this->finish(i, true);
      }
    }
    this->halt_children();
    return this->finish(this->last(), false);
  }
};

using Sequence = Ordered<Status::kFailure>;
using SequenceWithMemory = Ordered<Status::kFailure, Memory::kKeep>;
using Fallback = Ordered<Status::kSuccess>;
using ReactiveSequence = Reactive<Status::kFailure>;
using ReactiveFallback = Reactive<Status::kSuccess>;

// A threshold as written: 1..n, or -k for "all but k-1" (-1: all).
int threshold(NodeArgs& a, const char* name, int n) {
  const int t = a.literal<int>(name);
  if (t >= 1 && t <= n) return t;
  if (t <= -1 && t >= -n) return n + 1 + t;
  throw BuildError(
      fmt::format("parameter '{}' of '{}' has a bad value '{}' (expected 1 to {}, the number of "
                  "children, or -1 to -{}: -1 for all, -k for all but k-1)",
                  name, a.type, t, n, n));
}

// Ticks the unfinished children in order and checks after each one: the
// first threshold met ends the node at once (the children after it are not
// ticked this tick, the RUNNING ones are halted). FAILURE once
// failure_threshold failed or success became impossible (with the reason
// of the first failed child), SUCCESS once success_threshold succeeded.
class Parallel final : public Node {
 public:
  explicit Parallel(NodeArgs& a) : Node(a) {
    const int n = static_cast<int>(children_.size());
    success_threshold_ = threshold(a, "success_threshold", n);
    failure_threshold_ = threshold(a, "failure_threshold", n);
  }

 private:
  Status on_tick() override {
    const int n = static_cast<int>(children_.size());
    int succeeded = 0, failed = 0;
    const Node* first_failed = nullptr;
    for (auto& c : children_) {
      Status s = c->status();
      if (!is_done(s)) s = c->tick();
      if (s == Status::kFailure) {
        ++failed;
        if (!first_failed) first_failed = c.get();
        if (failed >= failure_threshold_ || n - failed < success_threshold_) {
          FailureReason r = first_failed->failure();
          halt_children();
          return fail(r);
        }
      } else if (s == Status::kSuccess && ++succeeded >= success_threshold_) {
        halt_children();
        return Status::kSuccess;
      }
    }
    return Status::kRunning;
  }
  int success_threshold_ = 0;
  int failure_threshold_ = 0;
};

// Ticks every unfinished child each tick until all have finished; then
// SUCCESS if at most failures_allowed failed, else FAILURE with the reason
// of the first (in child order) that failed.
class ParallelAll final : public Node {
 public:
  explicit ParallelAll(NodeArgs& a)
      : Node(a), failures_allowed_(a.literal<int>("failures_allowed")) {}

 private:
  Status on_tick() override {
    bool running = false;
    for (auto& c : children_) {
      Status s = c->status();
      if (!is_done(s)) s = c->tick();
      running = running || s == Status::kRunning;
    }
    if (running) return Status::kRunning;
    int failed = 0;
    FailureReason first;
    for (const auto& c : children_) {
      if (c->status() != Status::kFailure) continue;
      if (failed++ == 0) first = c->failure();
    }
    halt_children();
    if (failed > failures_allowed_) return fail(first);
    return Status::kSuccess;
  }
  int failures_allowed_;
};

// Picks a child by a blackboard value: the first of `cases` equal to the
// value's text (3, fast, true), else the last child (the default). Re-read
// every tick: when the pick changes, the RUNNING child is halted and the
// new one starts in the same tick.
class Switch final : public Node {
 public:
  explicit Switch(NodeArgs& a)
      : Node(a),
        variable_(a.input<Value>("variable")),
        cases_(a.literal<std::vector<std::string>>("cases")) {
    if (children_.size() != cases_.size() + 1)
      throw BuildError(fmt::format(
          "'switch' has {} cases and {} children (expected {} children: one per case, in the "
          "order of cases:, then the default)",
          cases_.size(), children_.size(), cases_.size() + 1));
  }

 private:
  Status on_tick() override {
    const std::string text = variable_.get().format();
    std::size_t pick = cases_.size();
    for (std::size_t i = 0; i < cases_.size(); ++i)
      if (cases_[i] == text) {
        pick = i;
        break;
      }
    if (status() == Status::kRunning && pick != current_) halt_children();
    current_ = pick;
    Node& c = *children_[pick];
    const Status s = c.tick();
    if (s == Status::kRunning) return s;
    FailureReason r = c.failure();
    halt_children();
    return s == Status::kFailure ? fail(r) : s;
  }
  Input<Value> variable_;
  std::vector<std::string> cases_;
  std::size_t current_ = 0;
};

// Named states, each a subtree; when a state's subtree finishes, its outcome
// (the failure code, else "failure"; or "success") picks the next state or
// a terminal SUCCESS/FAILURE; the next state starts at the next tick. An
// outcome without a transition ends the machine with that outcome.
class StateMachine final : public Node {
 public:
  explicit StateMachine(NodeArgs& a) : Node(a), names_(a.child_names), transitions_(a.transitions) {
    initial_ = index_of(a.literal<std::string>("initial"));
    max_transitions_ = a.literal<int>("max_transitions");
  }

 private:
  std::size_t index_of(const std::string& name) const {
    for (std::size_t i = 0; i < names_.size(); ++i)
      if (names_[i] == name) return i;
    throw BuildError(
        fmt::format("state_machine has no state '{}' (expected one of its states)", name));
  }
  Status on_tick() override {
    if (status() != Status::kRunning) {
      current_ = initial_;
      taken_ = 0;
    }
    Node& state = *children_[current_];
    const Status s = state.tick();
    if (s == Status::kRunning) return s;
    const auto& t = transitions_[current_];
    auto it = t.end();
    if (s == Status::kFailure) {
      it = t.find(state.failure().code);
      if (it == t.end()) it = t.find("failure");
    } else {
      it = t.find("success");
    }
    if (it == t.end() || it->second == "SUCCESS" || it->second == "FAILURE") {
      const std::string target = it == t.end() ? "" : it->second;
      FailureReason reason = state.failure();
      state.halt();
      if (target == "SUCCESS" || (target.empty() && s == Status::kSuccess)) return Status::kSuccess;
      if (s == Status::kFailure) return fail(reason);
      return fail(codes::kStateMachineFailure,
                  fmt::format("state '{}' succeeded and maps to FAILURE", names_[current_]));
    }
    state.halt();
    if (++taken_ > max_transitions_)
      return fail(
          codes::kStateMachineLimit,
          fmt::format("more than {} transitions (last into '{}')", max_transitions_, it->second));
    // The next state starts at the next tick: one state tick per tick.
    current_ = index_of(it->second);
    return Status::kRunning;
  }
  void on_halt() override { halt_children(); }
  // RUNNING between states whenever a transition leads to a state.
  bool may_run() const override {
    for (const auto& t : transitions_)
      for (const auto& [outcome, target] : t)
        if (target != "SUCCESS" && target != "FAILURE") return true;
    return Node::may_run();
  }

  std::vector<std::string> names_;
  std::vector<std::map<std::string, std::string>> transitions_;
  std::size_t initial_ = 0;
  std::size_t current_ = 0;
  int max_transitions_ = 100;
  int taken_ = 0;
};

// A control node over a list of one or more children, built as N.
template <class N>
NodeType over_children(std::string name, std::string meaning) {
  NodeType t(std::move(name), NodeKind::kControl, std::move(meaning));
  t.children(1).make<N>();
  return t;
}

}  // namespace

void register_control_nodes(Registry& r) {
  r.add(over_children<Sequence>(
      "sequence",
      "Ticks children in order, resuming at the RUNNING one; fails at the first FAILURE"));
  r.add(over_children<SequenceWithMemory>(
      "sequence_with_memory",
      "Like sequence, but a FAILURE or halt keeps its place: the next run resumes at "
      "the child that failed, not re-running those that succeeded"));
  r.add(over_children<ReactiveSequence>(
      "reactive_sequence",
      "Re-ticks children from the first every tick; a failing earlier child halts the "
      "RUNNING one"));
  r.add(over_children<Fallback>(
      "fallback", "Tries children in order until one succeeds, resuming at the RUNNING one"));
  r.add(over_children<ReactiveFallback>(
      "reactive_fallback",
      "Re-tries children from the first every tick; an earlier success halts the "
      "RUNNING one"));
  r.add(over_children<Parallel>(
            "parallel",
            "Ticks children in order each tick until the success or failure threshold is "
            "met (checked after each child), then halts the rest")
            .input<int>("success_threshold", -1,
                        "children that must succeed (-1: all, -k: all but k-1)")
            .input<int>("failure_threshold", 1,
                        "children whose failure fails it (-1: all, -k: all but k-1)"));
  r.add(over_children<ParallelAll>(
            "parallel_all",
            "Ticks all children each tick until every one has finished; FAILURE if more "
            "than failures_allowed failed")
            .input<int>("failures_allowed", 0, "children that may fail with it still succeeding")
            .at_least(0));
  r.add(NodeType("switch", NodeKind::kControl,
                 "Runs the child of the case equal to a blackboard value (re-read every tick), "
                 "else the last child")
            .input<Value>("variable", "the blackboard entry whose value picks the child")
            .reference_only()
            .input<std::vector<std::string>>("cases",
                                             "values, one per child; the last child "
                                             "is the default")
            .children(2)
            .make<Switch>());
  r.add(NodeType("state_machine", NodeKind::kControl,
                 "Named states, each a subtree; outcomes (success, failure, a failure code) pick "
                 "the next state or SUCCESS/FAILURE")
            .input<std::string>("initial", "name of the first state")
            .input<int>("max_transitions", 100,
                        "bound on transitions per run (then FAILURE "
                        "state_machine_limit)")
            .at_least(1)
            .returns(
                {std::string(codes::kStateMachineFailure), std::string(codes::kStateMachineLimit)})
            .shape(Shape::kStates)
            .make<StateMachine>());
}

}  // namespace dock6d::exec
