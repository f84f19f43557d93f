// Behavior-tree nodes: the base class every node derives from, the base
// classes for leaves (condition, synchronous action, stateful action,
// asynchronous action), and typed access to parameters (Input<T>, Output<T>).
//
// Writing a leaf node type (the easiest path):
//
//   class WaitForTag : public StatefulActionNode {
//    public:
//     WaitForTag(NodeArgs& args, Camera& camera)        // extra context is yours
//         : StatefulActionNode(args), camera_(camera),
//           tag_(args.input<int>("tag")),                 // literal or "{ref}"
//           out_(args.output<std::vector<double>>("out")) {}
//    private:
//     Status on_start() override { return on_running(); }
//     Status on_running() override {
//       if (auto seen = camera_.find(tag_.get())) { out_.set(*seen); return Status::kSuccess; }
//       if (elapsed() > 2.0) return fail("target_lost", "tag not seen for 2 s");
//       return Status::kRunning;
//     }
//     void on_halted() override { camera_.stop(); }
//     Camera& camera_;
//     Input<int> tag_;
//     Output<std::vector<double>> out_;
//   };
//
// and declare + register it (registry.hpp) with a closure that captures the
// context the executive knows nothing about:
//
//   void register_skill_nodes(Registry& r, Camera& camera) {
//     r.add(NodeType("wait_for_tag", NodeKind::kAction, "Waits until a tag is seen")
//               .input<int>("tag", "AprilTag id to wait for")
//               .output<std::vector<double>>("out", "where the tag was seen")
//               .factory([&camera](NodeArgs& a) {
//                  return std::make_unique<WaitForTag>(a, camera); }));
//   }
//
// Rules the base classes enforce:
// - tick() and halt() are not virtual. A node implements on_tick()/on_halt()
//   or, for leaves, the hooks of its base class; halting a RUNNING node calls
//   its halt hook exactly once, halting a node that is not RUNNING only
//   resets it to IDLE.
// - A FAILURE always has a reason: use fail(code, message) or throw
//   NodeFailure. Reading a missing blackboard entry fails the node with
//   code "blackboard_missing".
// - The tick must not block: long computations belong in an AsyncActionNode.
// - may_run() says whether a tick can return RUNNING. The leaf base classes
//   answer for their kind (a condition or a synchronous action never does);
//   the loader refuses reactive nodes with several children that can run.
#pragma once

#include <atomic>
#include <exception>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stop_token>
#include <string>
#include <string_view>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

#include "executive/blackboard.hpp"
#include "executive/clock.hpp"
#include "executive/param.hpp"
#include "executive/status.hpp"

namespace dock6d::exec {

class Node;

// One status change, as trace sinks receive it.
struct TraceEvent {
  double t_s;
  const Node* node;
  Status status;
  bool halted;  // true: the node was RUNNING and got halted (status is IDLE)
};

class TraceSink {
 public:
  virtual ~TraceSink() = default;
  virtual void on_event(const TraceEvent& event) = 0;
};

// What all nodes of one tree share: the clock, the trace sinks and where
// `log` messages go.
class TreeContext {
 public:
  // level: "info", "warn" or "error"; node: the path of the node that logs.
  using LogFn =
      std::function<void(std::string_view level, const Node& node, std::string_view message)>;

  explicit TreeContext(const Clock* clock) : clock_(clock) {}
  // Default: "[t=1.5] info /sequence/log[0]: message" on stderr.
  void set_log(LogFn log) { log_ = std::move(log); }
  void log(std::string_view level, const Node& node, std::string_view message) const;
  const Clock& clock() const { return *clock_; }
  void set_clock(const Clock* clock) { clock_ = clock; }
  void add_sink(TraceSink* sink) { sinks_.push_back(sink); }
  void remove_sink(TraceSink* sink);
  void notify(const Node& node, Status status, bool halted) {
    if (sinks_.empty()) return;
    const TraceEvent e{clock_->now_s(), &node, status, halted};
    for (TraceSink* s : sinks_) s->on_event(e);
  }

 private:
  const Clock* clock_;
  std::vector<TraceSink*> sinks_;
  LogFn log_;
};

template <class T>
class Input;
template <class T>
class Output;

// What a node did over a run: one count per tick by the status it returned,
// and its halts while RUNNING. The trace logs status changes only (a
// condition that fails on three ticks in a row logs one FAILURE); these
// counts see every tick. Kept in the tree, never reset by the executive.
struct TickCounts {
  long ticks = 0;
  long running = 0;
  long successes = 0;
  long failures = 0;
  long halts = 0;
};

// Pre- and post-conditions any node can carry (missions/README.md): before
// a tick that would start the node (it is not RUNNING), `failure_if` true
// fails it (code precondition_failed) and `success_if` true succeeds it,
// both without ticking it (an entry with no value yet counts as false);
// after a tick that ends it, the entries of on_success / on_failure are
// written.
struct NodeConditions {
  std::string failure_if;  // bool blackboard entry, "" for none
  std::string success_if;
  std::vector<std::pair<std::string, Value>> on_success;  // entry -> value
  std::vector<std::pair<std::string, Value>> on_failure;
  bool empty() const {
    return failure_if.empty() && success_if.empty() && on_success.empty() && on_failure.empty();
  }
};

// Everything a factory gets to build one node: its identity, its checked
// parameters, its children (control nodes and decorators) and the context.
class NodeArgs {
 public:
  std::string type;   // node type name, e.g. "wait"
  std::string path;   // position in the tree, e.g. "/sequence/wait[1]"
  std::string label;  // the node's own path segment
  TreeContext* context = nullptr;
  Blackboard* blackboard = nullptr;
  std::map<std::string, ParamValue, std::less<>> params;  // declared params, defaults filled in
  std::vector<std::unique_ptr<Node>> children;
  // Names of the children for nodes whose children are named: recover (the
  // failure code each recovery handles, "" for the main child), state_machine
  // (state names).
  std::vector<std::string> child_names;
  // state_machine: for each state, outcome ("success", "failure" or a
  // failure code) -> next state name or "SUCCESS"/"FAILURE".
  std::vector<std::map<std::string, std::string>> transitions;
  // subtree: the included file's blackboard scope, owned by the node.
  std::unique_ptr<Blackboard> scope;
  // The node's pre- and post-conditions (reserved keys of every node).
  NodeConditions conditions;

  // True if the parameter was given or has a default.
  bool has(std::string_view name) const { return params.contains(name); }
  // A parameter as a typed input: the literal, or the blackboard entry it references.
  // T must be the declared type (Value for "any"); a mismatch is a bug and throws std::logic_error.
  template <class T>
  Input<T> input(std::string_view name) const;
  template <class T>
  Output<T> output(std::string_view name) const;
  // A parameter that the node needs at build time (e.g. retry's attempts).
  // Throws BuildError if it is a reference.
  template <class T>
  T literal(std::string_view name) const;

  const ParamValue& param(std::string_view name, const ValueType& type) const;
};

class Node {
 public:
  explicit Node(NodeArgs& args);
  virtual ~Node() = default;
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  // Ticks the node once and reports a changed status to the trace.
  Status tick() {
    const Status before = status_;
    Status s;
    try {
      if (!conditions_) {
        s = on_tick();
      } else if (!precondition(s)) {
        s = on_tick();
        postcondition(s);
      }
    } catch (const NodeFailure& f) {
      s = fail(f.code(), f.message());
    }
    count(s);
    status_ = s;
    if (s != before) {
      last_status_ = s;
      halted_ = false;
      context_->notify(*this, s, false);
    }
    return s;
  }

  // Stops a RUNNING node (its halt hook runs exactly once) and resets any node to IDLE.
  void halt() {
    if (status_ == Status::kRunning) {
      on_halt();
      ++counts_.halts;
      status_ = Status::kIdle;
      halted_ = true;
      context_->notify(*this, Status::kIdle, true);
    } else {
      status_ = Status::kIdle;
    }
  }

  Status status() const { return status_; }
  // The last status it reported (stays SUCCESS/FAILURE after a reset), for views.
  Status last_status() const { return last_status_; }
  // True if the last thing that happened to it was a halt while RUNNING.
  bool halted() const { return halted_; }
  // Every tick's outcome and every halt so far.
  const TickCounts& counts() const { return counts_; }
  // True if a tick of this node can return RUNNING. Default: a leaf can (a
  // leaf that never does derives from ConditionNode or SyncActionNode), a
  // node with children can if one of its children can; nodes that return
  // RUNNING themselves (between retries, states, ...) override it.
  virtual bool may_run() const;
  // The pre- and post-conditions, or null.
  const NodeConditions* conditions() const { return conditions_.get(); }
  // Valid when the last reported status is FAILURE.
  const FailureReason& failure() const { return failure_; }
  const std::string& type() const { return type_; }
  const std::string& path() const { return path_; }
  const std::string& label() const { return label_; }
  const std::vector<std::unique_ptr<Node>>& children() const { return children_; }
  // "duration_s=1.5 code=x": the parameters as written, for tree views.
  const std::string& summary() const { return summary_; }
  void set_summary(std::string s) { summary_ = std::move(s); }
  // Its output parameters, in name order: parameter name -> the blackboard
  // entry it writes (what the trace shows with a SUCCESS).
  const std::vector<std::pair<std::string, std::string>>& outputs() const { return outputs_; }
  // The value in an output's entry (an outputs() second), or null when it has none yet.
  const Value* output_value(std::string_view entry) const { return blackboard_->find(entry); }

 protected:
  virtual Status on_tick() = 0;
  // Called once when a RUNNING node is halted. Control nodes halt their children here.
  virtual void on_halt() { halt_children(); }

  // Fails with a new reason (this node is where it originated).
  Status fail(std::string_view code, std::string message);
  // Fails with a child's reason, passing it up unchanged.
  Status fail(const FailureReason& reason) {
    failure_ = reason;
    return Status::kFailure;
  }
  double now_s() const { return context_->clock().now_s(); }
  TreeContext& context() const { return *context_; }
  Blackboard& blackboard() const { return *blackboard_; }
  // Halts the RUNNING children from index `from` on and resets the rest to IDLE.
  void halt_children(std::size_t from = 0) {
    for (std::size_t i = from; i < children_.size(); ++i) children_[i]->halt();
  }

  std::vector<std::unique_ptr<Node>> children_;

 private:
  // True if a precondition decided the tick (its status in `s`).
  bool precondition(Status& s);
  void postcondition(Status s);
  void count(Status s) {
    ++counts_.ticks;
    if (s == Status::kRunning) ++counts_.running;
    if (s == Status::kSuccess) ++counts_.successes;
    if (s == Status::kFailure) ++counts_.failures;
  }

  Status status_ = Status::kIdle;
  TickCounts counts_;
  std::unique_ptr<NodeConditions> conditions_;
  Status last_status_ = Status::kIdle;
  bool halted_ = false;
  TreeContext* context_;
  Blackboard* blackboard_;
  std::string type_;
  std::string path_;
  std::string label_;
  std::string summary_;
  std::vector<std::pair<std::string, std::string>> outputs_;
  FailureReason failure_;
};

// A condition: answers SUCCESS or FAILURE at once, never RUNNING.
class ConditionNode : public Node {
 public:
  using Node::Node;
  bool may_run() const final { return false; }

 protected:
  // True: SUCCESS. False: FAILURE with code "check_failed" and why_not() as
  // message (or fail()/throw NodeFailure yourself for another code).
  virtual bool check() = 0;
  virtual std::string why_not() const { return type() + " is false"; }

 private:
  Status on_tick() final {
    return check() ? Status::kSuccess : fail(codes::kCheckFailed, why_not());
  }
};

// An action that finishes within its tick: SUCCESS or FAILURE.
class SyncActionNode : public Node {
 public:
  using Node::Node;
  bool may_run() const final { return false; }

 protected:
  virtual Status run() = 0;

 private:
  Status on_tick() final;
};

// An action that runs over several ticks: on_start() the first tick,
// on_running() the following ones while it returns RUNNING, on_halted() if
// halted while RUNNING. tick() is sealed so halting cannot be broken.
class StatefulActionNode : public Node {
 public:
  using Node::Node;
  bool may_run() const final { return true; }

 protected:
  virtual Status on_start() = 0;
  virtual Status on_running() = 0;
  virtual void on_halted() {}
  // Seconds of the tree's clock since on_start().
  double elapsed() const { return now_s() - start_s_; }

 private:
  Status on_tick() final {
    if (status() == Status::kRunning) return on_running();
    start_s_ = now_s();
    return on_start();
  }
  void on_halt() final { on_halted(); }
  double start_s_ = 0.0;
};

// An action whose work runs off the tick thread. The first tick calls
// prepare() (read inputs here: the blackboard is not thread-safe), starts
// compute() on a worker thread and returns RUNNING; later ticks return
// RUNNING until it is done, then call finish() (write outputs here) and
// return what finish() returns. A halt requests stop through the stop_token,
// waits for compute() to return and calls on_cancelled().
//
// With a deterministic (simulated) clock the tick after the start waits for
// compute() to end, so the trace does not depend on the machine's speed;
// with a wall clock ticks only poll.
class AsyncActionNode : public Node {
 public:
  using Node::Node;
  ~AsyncActionNode() override;
  bool may_run() const final { return true; }

 protected:
  virtual void prepare() {}
  // Runs on the worker thread. Return SUCCESS or FAILURE, or throw
  // NodeFailure to fail with a reason. Must return soon after stop is requested.
  virtual Status compute(std::stop_token stop) = 0;
  // Back on the tick thread with compute()'s status: write outputs, and
  // return the node's status (the default turns a bare FAILURE into code
  // "action_failed"; return fail(code, message) for a better reason).
  virtual Status finish(Status computed);
  virtual void on_cancelled() {}

 private:
  Status on_tick() final;
  void on_halt() final;
  std::jthread worker_;
  std::atomic<bool> done_{false};
  Status result_ = Status::kIdle;
  std::exception_ptr error_;
};

// Typed read access to one parameter: a literal fixed at load time, or a
// blackboard entry resolved (and cached) at the first get().
template <class T>
class Input {
 public:
  Input() = default;
  static Input literal(T v) {
    Input in;
    in.literal_ = std::move(v);
    return in;
  }
  static Input reference(Blackboard& bb, std::string key) {
    Input in;
    in.bb_ = &bb;
    in.key_ = std::move(key);
    return in;
  }
  // The value; throws NodeFailure("blackboard_missing"/"blackboard_type").
  const T& get() const {
    if (!bb_) return *literal_;
    if (!entry_) {
      entry_ = bb_->find(key_);
      if (!entry_) Blackboard::throw_missing(key_);
    }
    if constexpr (std::is_same_v<T, Value>) {
      return *entry_;
    } else {
      if (const T* p = entry_->get_if<T>()) return *p;
      if constexpr (std::is_same_v<T, double>) {
        if (const int* i = entry_->get_if<int>()) return converted_ = *i;
      }
      Blackboard::throw_type(key_, *entry_, ValueTraits<T>::name);
    }
  }
  bool is_reference() const { return bb_ != nullptr; }
  const std::string& key() const { return key_; }

 private:
  std::optional<T> literal_;
  Blackboard* bb_ = nullptr;
  std::string key_;
  mutable Blackboard::Entry* entry_ = nullptr;
  mutable std::conditional_t<std::is_same_v<T, double>, double, char> converted_{};
};

// Typed write access to the blackboard entry an output parameter names.
template <class T>
class Output {
 public:
  Output() = default;
  Output(Blackboard& bb, std::string key) : bb_(&bb), key_(std::move(key)) {}
  // Writes; throws NodeFailure("blackboard_type") if the entry holds another type.
  void set(T v) const {
    if (!entry_) entry_ = &bb_->ensure(key_);
    if constexpr (std::is_same_v<T, Value>) {
      if (!entry_->empty() && entry_->type != v.type)
        Blackboard::throw_type(key_, *entry_, v.type->name);
      *entry_ = std::move(v);
    } else {
      const ValueType* t = &value_type<T>();
      if (entry_->type == t) {
        *std::any_cast<T>(&entry_->data) = std::move(v);
        return;
      }
      if (!entry_->empty()) Blackboard::throw_type(key_, *entry_, t->name);
      *entry_ = make_value(std::move(v));
    }
  }
  const std::string& key() const { return key_; }

 private:
  Blackboard* bb_ = nullptr;
  std::string key_;
  mutable Blackboard::Entry* entry_ = nullptr;
};

template <class T>
Input<T> NodeArgs::input(std::string_view name) const {
  const ParamValue& p = param(name, value_type<T>());
  if (p.is_reference()) return Input<T>::reference(*blackboard, p.reference);
  if constexpr (std::is_same_v<T, Value>) {
    return Input<T>::literal(p.literal);
  } else {
    return Input<T>::literal(*p.literal.get_if<T>());
  }
}

template <class T>
Output<T> NodeArgs::output(std::string_view name) const {
  const ParamValue& p = param(name, value_type<T>());
  return Output<T>(*blackboard, p.reference);
}

template <class T>
T NodeArgs::literal(std::string_view name) const {
  const ParamValue& p = param(name, value_type<T>());
  if (p.is_reference())
    throw BuildError("parameter '" + std::string(name) + "' of '" + type +
                     "' must be a literal (expected a " + std::string(ValueTraits<T>::name) +
                     ", not a reference)");
  if constexpr (std::is_same_v<T, Value>) {
    return p.literal;
  } else {
    return *p.literal.get_if<T>();
  }
}

}  // namespace dock6d::exec
