// How a skill node says what it takes, once. The node class has an
// `Options` struct with in-class defaults (units in the names) and one
// static declaration next to it that binds each mission parameter to a
// member of Options: the registered default is that member's value in
// Options{}, and the factory reads the mission's literals into an Options
// before it builds the node. `dock6d nodes`, validation and errors come
// from the declaration (executive/registry.hpp), so nothing is written twice.
//
//   struct LiftOptions {
//     double height_m = 0.05;
//     bool balance_wheel = true;
//   };
//   class Lift final : public ArmNode<LiftOptions> {  // robot_action.hpp
//    public:
//     using ArmNode::ArmNode;  // Lift(exec::NodeArgs&, SkillContext&, const Options&)
//     static Declaration<Lift> declare() {
//       using O = Options;
//       return Declaration<Lift>("lift", "Lifts ...")
//           .param("height_m", &O::height_m, "how far up", above(0))
//           .param("balance_wheel", &O::balance_wheel, kBalanceWheelDoc);
//     }
//   };
//   const NodeDeclaration& lift_node() { return declaration_of<Lift>(); }
//
// A parameter can sit deeper in Options (an algorithm's own options struct
// kept whole): `.param("coast_s", member(&Options::search, &SearchOptions::coast_s), ...)`.
// Blackboard ports (inputs the node reads with exec::Input<T>, outputs) have
// no Options member: `.input<Pose>("target", ...)`, `.output<Pose>("out", ...)`.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "executive/node.hpp"
#include "executive/registry.hpp"
#include "skills/skill_context.hpp"

namespace dock6d::skills::nodes {

// A skill node type's declaration, whatever its node class.
class NodeDeclaration {
 public:
  virtual ~NodeDeclaration() = default;
  // The node type, its factory building nodes on `context` (which must
  // outlive every tree built from it).
  virtual exec::NodeType node_type(SkillContext& context) const = 0;
  // Each parameter bound to an Options member, with that member as it is
  // in Options{} (what the declaration registered as its default).
  struct BoundDefault {
    std::string param;
    exec::Value options_default;
  };
  virtual std::vector<BoundDefault> bound_defaults() const = 0;
};

// A check of a parameter's literal values (executive/registry.hpp), given
// with the parameter: .param("speed_rad_s", &O::speed_rad_s, "joint speed", above(0)).
using Check = std::function<void(exec::NodeType&)>;
inline Check at_least(double lo) {
  return [lo](exec::NodeType& t) { t.at_least(lo); };
}
inline Check above(double lo) {
  return [lo](exec::NodeType& t) { t.greater_than(lo); };
}
inline Check one_of(std::vector<std::string> choices) {
  return [choices](exec::NodeType& t) { t.one_of(choices); };
}

// The member path o.*outer.*inner, for parameters that sit in a struct
// inside Options.
template <class Outer, class Group, class T>
auto member(Group Outer::*outer, T Group::*inner) {
  return [outer, inner](Outer& o) -> T& { return (o.*outer).*inner; };
}
// The member path group(o).*inner, where group (a member pointer or a
// member(...) path into Options) leads to a struct inside Options: for
// option groups several nodes declare alike (wheel_params.hpp).
template <class Options, class Field, class Group, class T>
auto member_of(Field group, T Group::*inner) {
  return [group, inner](Options& o) -> T& { return std::invoke(group, o).*inner; };
}

template <class Node>
class Declaration final : public NodeDeclaration {
 public:
  using Options = typename Node::Options;

  Declaration(std::string name, exec::NodeKind kind, std::string meaning)
      : type_(std::move(name), kind, std::move(meaning)) {}
  // The kind from the node's class: a condition or an action.
  Declaration(std::string name, std::string meaning)
      : Declaration(std::move(name),
                    std::is_base_of_v<exec::ConditionNode, Node> ? exec::NodeKind::kCondition
                                                                 : exec::NodeKind::kAction,
                    std::move(meaning)) {}

  // A literal parameter read into field(options): a member pointer
  // (&Options::speed_rad_s) or member(...). Its default is its value in Options{}.
  template <class Field, class... Checks>
  Declaration& param(std::string name, Field field, std::string meaning, Checks... checks) {
    using T = std::remove_cvref_t<std::invoke_result_t<Field&, Options&>>;
    Options defaults{};
    type_.input<T>(name, std::invoke(field, defaults), std::move(meaning));
    (checks(type_), ...);
    bindings_.push_back({name,
                         [field, name](const exec::NodeArgs& a, Options& o) {
                           std::invoke(field, o) = a.literal<T>(name);
                         },
                         [field](const Options& o) {
                           Options copy = o;
                           return exec::make_value(std::invoke(field, copy));
                         }});
    return *this;
  }
  // A required blackboard input, or an output (the entry the node writes).
  template <class T>
  Declaration& input(std::string name, std::string meaning) {
    type_.input<T>(std::move(name), std::move(meaning));
    return *this;
  }
  template <class T>
  Declaration& output(std::string name, std::string meaning) {
    type_.output<T>(std::move(name), std::move(meaning));
    return *this;
  }

  // The failure codes the node returns (what a mission's `on:` may name).
  Declaration& returns(std::vector<std::string> codes) {
    type_.returns(std::move(codes));
    return *this;
  }

  // The input declared last need not be given (the node tests NodeArgs::has()).
  Declaration& optional() {
    type_.optional();
    return *this;
  }
  // Declares a group of parameters several nodes share: declare(*this).
  template <class Group>
  Declaration& with(Group&& declare) {
    declare(*this);
    return *this;
  }

  // The mission's parameters (defaults filled in by the loader) as Options.
  // Throws exec::BuildError when a bound parameter is a reference.
  Options read(const exec::NodeArgs& args) const {
    Options o{};
    for (const Binding& b : bindings_) b.read(args, o);
    return o;
  }

  exec::NodeType node_type(SkillContext& context) const override {
    exec::NodeType t = type_;
    t.factory([this, &context](exec::NodeArgs& a) -> std::unique_ptr<exec::Node> {
      return std::make_unique<Node>(a, context, read(a));
    });
    return t;
  }
  std::vector<BoundDefault> bound_defaults() const override {
    const Options defaults{};
    std::vector<BoundDefault> out;
    for (const Binding& b : bindings_) out.push_back({b.name, b.value(defaults)});
    return out;
  }

 private:
  struct Binding {
    std::string name;
    std::function<void(const exec::NodeArgs&, Options&)> read;
    std::function<exec::Value(const Options&)> value;
  };
  exec::NodeType type_;
  std::vector<Binding> bindings_;
};

// The one declaration of Node: what Node::declare() returns, made once.
template <class Node>
const NodeDeclaration& declaration_of() {
  static const Declaration<Node> d = Node::declare();
  return d;
}

}  // namespace dock6d::skills::nodes
