// Node base classes (see node.hpp).
#include "executive/node.hpp"

#include <algorithm>
#include <cctype>
#include <iostream>
#include <stdexcept>

namespace dock6d::exec {

std::string reference_name(std::string_view text) {
  if (text.size() < 3 || text.front() != '{' || text.back() != '}') return {};
  std::string_view inner = text.substr(1, text.size() - 2);
  for (char c : inner)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-'))
      return {};
  return std::string(inner);
}

void TreeContext::log(std::string_view level, const Node& node, std::string_view message) const {
  if (log_) return log_(level, node, message);
  std::cerr << "[t=" << format_double(clock_->now_s()) << "] " << level << " " << node.path()
            << ": " << message << "\n";
}

void TreeContext::remove_sink(TraceSink* sink) {
  sinks_.erase(std::remove(sinks_.begin(), sinks_.end(), sink), sinks_.end());
}

const ParamValue& NodeArgs::param(std::string_view name, const ValueType& t) const {
  auto it = params.find(name);
  if (it == params.end())
    throw std::logic_error("node '" + type + "' has no value for parameter '" + std::string(name) +
                           "' (not declared, or optional and not given: check has())");
  if (it->second.spec && it->second.spec->type != &t)
    throw std::logic_error("node '" + type + "' reads parameter '" + std::string(name) + "' as " +
                           std::string(t.name) + " but declares it " +
                           std::string(it->second.spec->type->name));
  return it->second;
}

Node::Node(NodeArgs& args)
    : children_(std::move(args.children)),
      context_(args.context),
      blackboard_(args.blackboard),
      type_(args.type),
      path_(args.path),
      label_(args.label) {
  if (!context_ || !blackboard_)
    throw std::logic_error("node '" + args.path + "' built without a context or blackboard");
  if (!args.conditions.empty())
    conditions_ = std::make_unique<NodeConditions>(std::move(args.conditions));
  for (const auto& [name, p] : args.params)
    if (p.spec && p.spec->output && p.is_reference()) outputs_.emplace_back(name, p.reference);
}

bool Node::may_run() const {
  if (children_.empty()) return true;
  return std::any_of(children_.begin(), children_.end(),
                     [](const auto& c) { return c && c->may_run(); });
}

bool Node::precondition(Status& s) {
  if (status_ == Status::kRunning) return false;
  // A guard whose entry has no value yet (its writer has not run) is false.
  const auto holds = [this](const std::string& key) {
    return !key.empty() && blackboard_->find(key) && blackboard_->get<bool>(key);
  };
  // Failure first: a guard that says "do not" wins over one that says "done".
  if (holds(conditions_->failure_if)) {
    s = fail(codes::kPreconditionFailed,
             "failure_if {" + conditions_->failure_if + "} is true, not started");
    return true;
  }
  if (holds(conditions_->success_if)) {
    s = Status::kSuccess;
    return true;
  }
  return false;
}

void Node::postcondition(Status s) {
  if (!is_done(s)) return;
  for (const auto& [key, value] :
       s == Status::kSuccess ? conditions_->on_success : conditions_->on_failure)
    blackboard_->set_value(key, value);
}

Status Node::fail(std::string_view code, std::string message) {
  failure_.code = std::string(code);
  failure_.message = std::move(message);
  failure_.node = path_;
  blackboard_->record_failure(failure_);
  return Status::kFailure;
}

Status SyncActionNode::on_tick() {
  const Status s = run();
  if (s == Status::kRunning || s == Status::kIdle)
    throw std::logic_error("synchronous action '" + path() + "' returned " +
                           std::string(to_string(s)) + " (expected SUCCESS or FAILURE)");
  return s;
}

AsyncActionNode::~AsyncActionNode() {
  if (worker_.joinable()) {
    worker_.request_stop();
    worker_.join();
  }
}

Status AsyncActionNode::on_tick() {
  if (status() != Status::kRunning) {
    prepare();
    done_.store(false, std::memory_order_relaxed);
    error_ = nullptr;
    result_ = Status::kIdle;
    worker_ = std::jthread([this](std::stop_token stop) {
      try {
        result_ = compute(stop);
      } catch (...) {
        error_ = std::current_exception();
      }
      done_.store(true, std::memory_order_release);
    });
    return Status::kRunning;
  }
  if (!context().clock().deterministic() && !done_.load(std::memory_order_acquire))
    return Status::kRunning;
  worker_.join();
  if (error_) std::rethrow_exception(error_);  // NodeFailure becomes this node's FAILURE
  if (result_ != Status::kSuccess && result_ != Status::kFailure)
    throw std::logic_error("async action '" + path() + "' computed " +
                           std::string(to_string(result_)) + " (expected SUCCESS or FAILURE)");
  return finish(result_);
}

Status AsyncActionNode::finish(Status computed) {
  return computed == Status::kFailure ? fail("action_failed", type() + " failed") : computed;
}

void AsyncActionNode::on_halt() {
  if (worker_.joinable()) {
    worker_.request_stop();
    worker_.join();
  }
  on_cancelled();
}

}  // namespace dock6d::exec
