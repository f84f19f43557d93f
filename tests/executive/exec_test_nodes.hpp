// Node types made for the executive's tests: `act` (an action) and `cond`
// (a condition), both meant to be scripted by the MissionHarness, plus a
// `probe` action with one parameter of every built-in type; and the mission
// text the tests wrap their trees in.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "executive/builtin_nodes.hpp"
#include "executive/testing/harness.hpp"

namespace dock6d::exec::test {

class Unscripted final : public SyncActionNode {
 public:
  using SyncActionNode::SyncActionNode;

 private:
  Status run() override { return Status::kSuccess; }
};

inline void register_test_nodes(Registry& r) {
  register_builtin_nodes(r);
  // Scripted: they fail with whatever code a test gives them.
  r.add(NodeType("act", NodeKind::kAction, "test action (scripted)")
            .returns_any_code()
            .make<Unscripted>());
  r.add(NodeType("cond", NodeKind::kCondition, "test condition (scripted)")
            .returns_any_code()
            .make<Unscripted>());
  r.add(NodeType("probe", NodeKind::kAction, "test action with typed parameters")
            .input<bool>("flag", false, "a bool")
            .input<int>("count", 1, "an int")
            .at_least(0)
            .input<double>("gain", 0.5, "a double")
            .input<std::string>("mode", "fast", "a string")
            .one_of({"fast", "slow"})
            .input<std::vector<double>>("offsets", std::vector<double>{}, "a double[]")
            .output<double>("out", "written value")
            .optional()
            .make<Unscripted>());
}

inline std::unique_ptr<testing::MissionHarness> make_harness() {
  return std::make_unique<testing::MissionHarness>(register_test_nodes);
}

using Lines = std::vector<std::string>;

// A mission file around `tree` (the lines under tree:), 10 s at most.
inline std::string mission_text(const std::string& tree, double tick_period_s = 0.1) {
  return "mission: t\ntick_period_s: " + format_double(tick_period_s) +
         "\nmax_time_s: 10\ntree:\n" + tree;
}

// A scripted stand-in: every node of `type`, or with `path` only that one.
struct Scripted {
  std::string type;
  std::string path;  // "" for every node of the type
  std::string steps;
};

inline void apply(testing::MissionHarness& h, const std::vector<Scripted>& scripts) {
  for (const Scripted& s : scripts) {
    if (s.path.empty()) {
      h.script(s.type, s.steps);
    } else {
      h.script_path(s.type, s.path, s.steps);
    }
  }
}

// An expected outcome written like a script step: "SUCCESS", "FAILURE", or
// "FAILURE code" (the code is checked only when it is written).
struct Outcome {
  Status status = Status::kIdle;
  std::string code;
};

inline Outcome parse_outcome(const std::string& text) {
  const std::size_t space = text.find(' ');
  const std::string word = text.substr(0, space);
  if (word != "SUCCESS" && word != "FAILURE")
    throw std::invalid_argument("outcome '" + text + "' (expected SUCCESS or FAILURE [code])");
  return {word == "SUCCESS" ? Status::kSuccess : Status::kFailure,
          space == std::string::npos ? "" : text.substr(space + 1)};
}

}  // namespace dock6d::exec::test
