// The registry of node types: each type declares, once, its parameters
// (name, type, default, required, meaning, checks), the shape of its
// children and a factory. The loader validates missions against these
// declarations, `dock6d nodes` prints them, and errors quote them.
//
// Declaring and registering a leaf (see node.hpp for writing the class):
//
//   registry.add(NodeType("wait", NodeKind::kAction, "RUNNING until duration_s has passed")
//                    .input<double>("duration_s", 1.0, "seconds of mission time").at_least(0)
//                    .make<WaitNode>());
//
// A factory is any callable NodeArgs& -> unique_ptr<Node>, so it can capture
// context the executive knows nothing about (a robot, a camera):
//
//   .factory([robot](NodeArgs& a) { return std::make_unique<Search>(a, *robot); })
//   .make<Search>(robot)     // the same: constructs Search(args, robot)
//
// Registration functions compose: a program builds one Registry and calls
//   register_builtin_nodes(registry);              // executive/builtin_nodes.hpp
//   register_skill_nodes(registry, robot, ...);    // the skills' own function
// Registering a name twice is a bug (std::logic_error).
#pragma once

#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "executive/node.hpp"
#include "executive/param.hpp"

namespace dock6d::exec {

enum class NodeKind { kAction, kCondition, kControl, kDecorator };
std::string_view to_string(NodeKind kind);

// How a node's children are written in a mission file.
enum class Shape {
  kLeaf,      // `type: {params}`
  kChildren,  // `type: [children]` or `type: {params..., children: [...]}`
  kChild,     // `type: {params..., child: NODE}`
  kRecover,   // `recover: {params..., child: NODE, on: {code: NODE, ...}}`
  kStates,    // `state_machine: {initial: s, states: {s: {tree: NODE, on: {...}}}}`
  kSubtree,   // `subtree: {file: F, remap: {inner: "{outer}" | literal}}`
};

using Factory = std::function<std::unique_ptr<Node>(NodeArgs&)>;

inline constexpr int kUnbounded = std::numeric_limits<int>::max();

class NodeType {
 public:
  NodeType(std::string name, NodeKind kind, std::string meaning);

  // A required input of type T (use Value for "any type").
  template <class T>
  NodeType& input(std::string name, std::string meaning) {
    return add_param(std::move(name), value_type<T>(), std::move(meaning), true, false, {});
  }
  // An optional input with a default.
  template <class T>
  NodeType& input(std::string name, T default_value, std::string meaning) {
    Value d;
    if constexpr (std::is_same_v<T, Value>) {
      d = std::move(default_value);
    } else {
      d = make_value(std::move(default_value));
    }
    return add_param(std::move(name), value_type<T>(), std::move(meaning), false, false,
                     std::move(d));
  }
  // An output: the name of the blackboard entry the node writes (T's type).
  template <class T>
  NodeType& output(std::string name, std::string meaning) {
    return add_param(std::move(name), value_type<T>(), std::move(meaning), true, true, {});
  }

  // Modifiers of the parameter declared last.
  NodeType& optional();        // not required, no default: test with NodeArgs::has()
  NodeType& reference_only();  // must be written "{name}"
  NodeType& at_least(double lo);
  NodeType& greater_than(double lo);
  NodeType& at_most(double hi);
  NodeType& one_of(std::vector<std::string> choices);
  NodeType& snake_case();  // a failure-code-like identifier: [a-z][a-z0-9_]*
  NodeType& check(std::string expected, std::function<bool(const Value&)> ok);

  // The failure codes a node of this type returns itself (what a mission's
  // `on:` may name, `dock6d nodes` lists). Controls and decorators pass their
  // children's codes on and declare only the ones they make.
  NodeType& returns(std::vector<std::string> codes);
  // The node fails with the literal value of its parameter `param` as the
  // code (`fail`): a mission may name that value in `on:`.
  NodeType& returns_param(std::string param);
  // A scripted test double: it may fail with any code.
  NodeType& returns_any_code();

  NodeType& shape(Shape s);
  // Number of children (kChildren), inclusive.
  NodeType& children(int min, int max = kUnbounded);
  NodeType& factory(Factory f);
  template <class N, class... Extra>
  NodeType& make(Extra... extra) {
    return factory([extra...](NodeArgs& a) -> std::unique_ptr<Node> {
      return std::make_unique<N>(a, extra...);
    });
  }

  const std::string& name() const { return name_; }
  NodeKind kind() const { return kind_; }
  const std::string& meaning() const { return meaning_; }
  const std::vector<ParamSpec>& params() const { return params_; }
  const ParamSpec* param(std::string_view name) const;
  Shape child_shape() const { return shape_; }
  int min_children() const { return min_children_; }
  int max_children() const { return max_children_; }
  const Factory& get_factory() const { return factory_; }
  const std::vector<std::string>& codes() const { return codes_; }
  const std::string& code_param() const { return code_param_; }
  bool any_code() const { return any_code_; }

 private:
  NodeType& add_param(std::string name, const ValueType& type, std::string meaning, bool required,
                      bool output, std::optional<Value> def);
  ParamSpec& last();

  std::string name_;
  NodeKind kind_;
  std::string meaning_;
  std::vector<ParamSpec> params_;
  Shape shape_ = Shape::kLeaf;
  int min_children_ = 0;
  int max_children_ = 0;
  Factory factory_;
  std::vector<std::string> codes_;
  std::string code_param_;
  bool any_code_ = false;
};

// A limit of the robot's safety envelope a mission may set under `safety:`
// (declared by the program that drives a robot; the executive only checks
// the names and keeps the numbers, Tree::safety_limits).
struct SafetyLimitDecl {
  std::string name;
  double default_value = 0;
  std::string meaning;
};

class Registry {
 public:
  void add_safety_limit(SafetyLimitDecl limit) { safety_limits_.push_back(std::move(limit)); }
  const std::vector<SafetyLimitDecl>& safety_limits() const { return safety_limits_; }
  // Adds a type; throws std::logic_error if the name is taken or it has no factory.
  void add(NodeType type);
  const NodeType* find(std::string_view name) const;
  // Keeps the declaration, swaps the factory (the test harness's stand-ins).
  void replace_factory(std::string_view name, Factory factory);
  // All types sorted by name.
  std::vector<const NodeType*> types() const;
  std::vector<std::string> names() const;
  // The registered list of failure codes a mission may name in `on:`:
  // every code a node type declares (NodeType::returns) and the general
  // ones (status.hpp general_failure_codes()), sorted, each once.
  std::vector<std::string> failure_codes() const;
  // True when a registered type may return any code (a test double).
  bool any_code() const;

 private:
  std::map<std::string, NodeType, std::less<>> types_;
  std::vector<SafetyLimitDecl> safety_limits_;
};

// Text of a parameter's type, default and checks, as `dock6d nodes` shows it:
// "double, default 1, >= 0".
std::string describe_param(const ParamSpec& p);

}  // namespace dock6d::exec
