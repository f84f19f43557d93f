// Statuses a behavior-tree node returns, and the typed reason a FAILURE carries.
//
// A node's tick returns one of four statuses. A FAILURE always comes with a
// FailureReason: a machine-readable code (`target_lost`, `timeout`,
// `dock_miss`, ...; skills add their own, snake_case) and a human message.
// The reason travels up the tree unchanged (the parent that fails because of
// a child reports the child's reason), reaches the trace and is written to the
// blackboard as `failure_code`, `failure_message`, `failure_node`.
//
// Inside a node's tick, the easy way to fail with a reason is either
//   return fail("target_lost", "tag 3 not seen for 2.0 s");   // Node::fail
// or, from any depth of helper code called by the tick,
//   throw dock6d::exec::NodeFailure("target_lost", "tag 3 not seen");
// Both end the node's tick with FAILURE and that reason. Any other exception
// is a bug or an environment error: it stops the whole run (status "error").
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace dock6d::exec {

enum class Status : std::uint8_t {
  kIdle,     // not started, or reset/halted
  kRunning,  // started, needs more ticks
  kSuccess,
  kFailure,  // see Node::failure() for the reason
};

// "IDLE", "RUNNING", "SUCCESS", "FAILURE".
std::string_view to_string(Status status);

inline bool is_done(Status s) { return s == Status::kSuccess || s == Status::kFailure; }

struct FailureReason {
  std::string code;     // snake_case, e.g. "target_lost"
  std::string message;  // one line for humans
  std::string node;     // path of the node that failed first (filled in by the executive)

  bool empty() const { return code.empty(); }
};

// Thrown from inside a node's tick (or helpers it calls) to fail that node
// with a reason. Caught by Node::tick; never escapes the tree.
class NodeFailure : public std::runtime_error {
 public:
  NodeFailure(std::string code, std::string message)
      : std::runtime_error(code + ": " + message),
        code_(std::move(code)),
        message_(std::move(message)) {}
  const std::string& code() const { return code_; }
  const std::string& message() const { return message_; }

 private:
  std::string code_;
  std::string message_;
};

// Thrown by a node factory when its (already type-checked) parameters are
// inconsistent, e.g. a parallel threshold above its number of children. The
// loader reports it as a diagnostic at the node's position in the file.
// `what()` must read like a loader message: "... (expected ...)".
class BuildError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Failure codes the executive itself uses.
namespace codes {
inline constexpr std::string_view kTimeout = "timeout";
inline constexpr std::string_view kBlackboardMissing = "blackboard_missing";
inline constexpr std::string_view kBlackboardType = "blackboard_type";
inline constexpr std::string_view kInverted = "inverted";
inline constexpr std::string_view kForcedFailure = "forced_failure";
inline constexpr std::string_view kCheckFailed = "check_failed";
inline constexpr std::string_view kStateMachineLimit = "state_machine_limit";
inline constexpr std::string_view kMissionTimeout = "mission_timeout";
inline constexpr std::string_view kCancelled = "cancelled";
inline constexpr std::string_view kPreconditionFailed = "precondition_failed";
inline constexpr std::string_view kInterrupted = "interrupted";
inline constexpr std::string_view kSafetyStop = "safety_stop";
inline constexpr std::string_view kModuleDead = "module_dead";
inline constexpr std::string_view kStateMachineFailure = "state_machine_failure";
}  // namespace codes

// A failure code that belongs to no one node type: what any node, every
// condition, the tree or the run itself (`dock6d run`) fails with. With the
// codes each node type declares (NodeType::returns) they make the list a
// mission's `on:` may name (Registry::failure_codes()).
struct GeneralFailureCode {
  std::string_view code;
  std::string_view from;     // who fails with it
  std::string_view meaning;  // when
};
const std::vector<GeneralFailureCode>& general_failure_codes();

}  // namespace dock6d::exec
