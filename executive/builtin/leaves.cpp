// Generic leaves useful in any mission: wait, set, increment, check, log, fail.
#include <fmt/format.h>

#include <cmath>

#include "executive/builtin_nodes.hpp"

namespace dock6d::exec {
namespace {

class Wait final : public StatefulActionNode {
 public:
  explicit Wait(NodeArgs& a) : StatefulActionNode(a), duration_s_(a.input<double>("duration_s")) {}

 private:
  Status on_start() override {
    limit_s_ = duration_s_.get();
    if (limit_s_ < 0) throw NodeFailure("bad_value", fmt::format("duration_s is {}", limit_s_));
    return on_running();
  }
  // The tolerance absorbs the rounding of a simulated clock advanced in steps.
  Status on_running() override {
    return elapsed() >= limit_s_ - 1e-9 ? Status::kSuccess : Status::kRunning;
  }
  Input<double> duration_s_;
  double limit_s_ = 0.0;
};

class Set final : public SyncActionNode {
 public:
  explicit Set(NodeArgs& a)
      : SyncActionNode(a), key_(a.output<Value>("key")), value_(a.input<Value>("value")) {}

 private:
  Status run() override {
    key_.set(value_.get());
    return Status::kSuccess;
  }
  Output<Value> key_;
  Input<Value> value_;
};

class Increment final : public SyncActionNode {
 public:
  explicit Increment(NodeArgs& a)
      : SyncActionNode(a), key_(a.output<int>("key")), by_(a.input<int>("by")) {}

 private:
  Status run() override {
    const int* now = blackboard().get_if<int>(key_.key());
    if (!now && blackboard().contains(key_.key()))
      Blackboard::throw_type(key_.key(), *blackboard().find(key_.key()), "int");
    key_.set((now ? *now : 0) + by_.get());
    return Status::kSuccess;
  }
  Output<int> key_;
  Input<int> by_;
};

// Compares a blackboard entry with a value. Numbers compare as numbers (an
// int with a double too); strings, bools and lists compare for equality,
// strings also in order.
class Check final : public ConditionNode {
 public:
  explicit Check(NodeArgs& a)
      : ConditionNode(a), key_(a.input<Value>("key")), op_(a.literal<std::string>("op")) {
    if (a.has("value")) {
      value_ = a.input<Value>("value");
      has_value_ = true;
    } else if (op_ != "exists") {
      throw BuildError(fmt::format("check with op '{}' needs a value (expected value: ...)", op_));
    }
  }

 private:
  bool check() override {
    if (op_ == "exists") {
      const bool there = blackboard().contains(key_.key());
      why_ = fmt::format("'{}' is not on the blackboard", key_.key());
      return there;
    }
    const Value& have = key_.get();
    const Value& want = value_.get();
    int order = 0;
    bool comparable = true;
    auto num = [](const Value& v) -> std::optional<double> {
      if (auto* d = v.get_if<double>()) return *d;
      if (auto* i = v.get_if<int>()) return *i;
      return std::nullopt;
    };
    if (auto x = num(have), y = num(want); x && y) {
      order = *x < *y ? -1 : (*x > *y ? 1 : 0);
    } else if (auto* s = have.get_if<std::string>(), *t = want.get_if<std::string>(); s && t) {
      order = s->compare(*t) < 0 ? -1 : (s->compare(*t) > 0 ? 1 : 0);
    } else if (have.type == want.type) {
      order = have.format() == want.format() ? 0 : 2;  // 2: different, unordered
    } else {
      comparable = false;
    }
    if (!comparable)
      throw NodeFailure(std::string(codes::kBlackboardType),
                        fmt::format("cannot compare '{}' ({}) with {} ({})", key_.key(),
                                    have.type->name, want.format(), want.type->name));
    bool ok = false;
    if (op_ == "eq")
      ok = order == 0;
    else if (op_ == "ne")
      ok = order != 0;
    else if (order == 2)
      throw NodeFailure("bad_value", fmt::format("'{}' has no order", key_.key()));
    else if (op_ == "lt")
      ok = order < 0;
    else if (op_ == "le")
      ok = order <= 0;
    else if (op_ == "gt")
      ok = order > 0;
    else if (op_ == "ge")
      ok = order >= 0;
    why_ = fmt::format("{} = {}, expected {} {}", key_.key(), have.format(), op_, want.format());
    return ok;
  }
  std::string why_not() const override { return why_; }
  Input<Value> key_;
  std::string op_;
  Input<Value> value_;
  bool has_value_ = false;
  std::string why_;
};

// Replaces "{name}" in the text by the blackboard value (unknown names stay as written).
std::string interpolate(const std::string& text, const Blackboard& bb) {
  std::string out;
  std::size_t i = 0;
  while (i < text.size()) {
    const std::size_t open = text.find('{', i);
    if (open == std::string::npos) break;
    const std::size_t close = text.find('}', open);
    if (close == std::string::npos) break;
    out.append(text, i, open - i);
    const std::string name = text.substr(open + 1, close - open - 1);
    if (const Value* v = bb.find(name))
      out += v->format();
    else
      out.append(text, open, close - open + 1);
    i = close + 1;
  }
  out.append(text, i, std::string::npos);
  return out;
}

class Log final : public SyncActionNode {
 public:
  explicit Log(NodeArgs& a)
      : SyncActionNode(a),
        message_(a.literal<std::string>("message")),
        level_(a.literal<std::string>("level")) {}

 private:
  Status run() override {
    context().log(level_, *this, interpolate(message_, blackboard()));
    return Status::kSuccess;
  }
  std::string message_;
  std::string level_;
};

class Fail final : public SyncActionNode {
 public:
  explicit Fail(NodeArgs& a)
      : SyncActionNode(a),
        code_(a.input<std::string>("code")),
        message_(a.input<std::string>("message")) {}

 private:
  Status run() override { return fail(code_.get(), message_.get()); }
  Input<std::string> code_;
  Input<std::string> message_;
};

}  // namespace

void register_leaf_nodes(Registry& r) {
  r.add(NodeType("wait", NodeKind::kAction, "RUNNING until duration_s of mission time has passed")
            .input<double>("duration_s", "seconds of the tree's clock")
            .at_least(0)
            .make<Wait>());
  r.add(NodeType("set", NodeKind::kAction, "Writes a value to the blackboard")
            .output<Value>("key", "entry to write")
            .input<Value>("value", "value to write (a literal or a {reference})")
            .make<Set>());
  r.add(NodeType("increment", NodeKind::kAction,
                 "Adds `by` to an int entry (a missing entry counts as 0)")
            .output<int>("key", "int entry to change")
            .input<int>("by", 1, "amount to add")
            .make<Increment>());
  r.add(NodeType("check", NodeKind::kCondition,
                 "SUCCESS if a blackboard entry compares true with a value, else FAILURE "
                 "check_failed")
            .input<Value>("key", "the entry, as \"{name}\"")
            .reference_only()
            .input<std::string>("op", "eq", "comparison")
            .one_of({"eq", "ne", "lt", "le", "gt", "ge", "exists"})
            .input<Value>("value", "what to compare with (not needed for exists)")
            .optional()
            .make<Check>());
  r.add(NodeType("log", NodeKind::kAction,
                 "Logs a message ({name} is replaced by the blackboard value) and succeeds")
            .input<std::string>("message", "text to log")
            .input<std::string>("level", "info", "severity")
            .one_of({"info", "warn", "error"})
            .make<Log>());
  r.add(NodeType("fail", NodeKind::kAction, "FAILURE with the given reason")
            .input<std::string>("code", "failure code")
            .snake_case()
            .input<std::string>("message", "", "failure message")
            .returns_param("code")
            .make<Fail>());
}

void register_builtin_nodes(Registry& r) {
  register_control_nodes(r);
  register_decorator_nodes(r);
  register_leaf_nodes(r);
}

}  // namespace dock6d::exec
