// `dock6d nodes`: every registered node type with its parameters, printed
// from the declarations in the registry (the same ones validation uses).
#include <fmt/format.h>

#include <iostream>

#include "app/calibration_nodes.hpp"
#include "app/mission_run.hpp"
#include "executive/builtin_nodes.hpp"
#include "skills/skill_nodes.hpp"
#include "tools/cli/command.hpp"
#include "tools/cli/mission_registry.hpp"

namespace dock6d::cli {

exec::Registry make_mission_registry() {
  exec::Registry registry;
  exec::register_builtin_nodes(registry);
  // Declarations only: `dock6d run` binds the skills to a robot (app/mission_run.hpp).
  skills::register_skill_nodes(registry, skills::unbound_skill_context());
  tools::register_calibration_nodes(registry, skills::unbound_skill_context(),
                                    tools::unbound_calibration_context());
  tools::register_safety_limits(registry);  // a mission's safety: keys
  return registry;
}

namespace {

std::string children_text(const exec::NodeType& t) {
  switch (t.child_shape()) {
    case exec::Shape::kLeaf:
      return "";
    case exec::Shape::kChildren:
      return t.max_children() == exec::kUnbounded
                 ? fmt::format("children: a list of {} or more nodes", t.min_children())
                 : fmt::format("children: {} to {} nodes", t.min_children(), t.max_children());
    case exec::Shape::kChild:
      return "child: NODE";
    case exec::Shape::kRecover:
      return "child: NODE; on: {failure_code: NODE, ...; failure: NODE for any}";
    case exec::Shape::kStates:
      return "states: {NAME: {tree: NODE, on: {success|failure|CODE: NAME|SUCCESS|FAILURE}}}";
    case exec::Shape::kSubtree:
      return "remap: {inner_name: \"{outer_name}\" or a literal}";
  }
  return "";
}

int run_nodes() {
  const exec::Registry registry = make_mission_registry();
  for (const exec::NodeType* t : registry.types()) {
    std::cout << fmt::format("{} ({}): {}\n", t->name(), exec::to_string(t->kind()), t->meaning());
    std::size_t width = 4;
    for (const auto& p : t->params()) width = std::max(width, p.name.size());
    for (const auto& p : t->params())
      std::cout << fmt::format("    {:<{}}  {}: {}\n", p.name, width, exec::describe_param(p),
                               p.meaning);
    if (auto c = children_text(*t); !c.empty()) std::cout << "    " << c << "\n";
    if (!t->codes().empty() || !t->code_param().empty()) {
      std::string list;
      for (const auto& c : t->codes()) list += (list.empty() ? "" : ", ") + c;
      if (!t->code_param().empty())
        list += (list.empty() ? "" : ", ") + fmt::format("the value of {}", t->code_param());
      std::cout << "    fails with: " << list << "\n";
    }
  }
  std::cout << "\nEvery node also takes `name` (its label in traces) and these condition keys:\n"
               "    success_if  \"{entry}\": a bool entry; true before the node starts: SUCCESS "
               "without ticking it\n"
               "    failure_if  \"{entry}\": a bool entry; true before the node starts: FAILURE "
               "precondition_failed without ticking it\n"
               "    on_success  {entry: value, ...}: literals written when the node succeeds\n"
               "    on_failure  {entry: value, ...}: literals written when the node fails\n";
  std::cout << "\nFailure codes a mission can name in on: (recover, state_machine), besides the "
               "ones listed under each node (`failure` in recover: any code):\n";
  std::size_t code_width = 4;
  for (const auto& g : exec::general_failure_codes())
    code_width = std::max(code_width, g.code.size());
  for (const auto& g : exec::general_failure_codes())
    std::cout << fmt::format("    {:<{}}  {}: {}\n", g.code, code_width, g.from, g.meaning);
  std::cout << "\nSafety limits a mission can set under safety: {name: number} (the safety "
               "envelope below the skills, docs/outputs.md):\n";
  std::size_t limit_width = 4;
  for (const auto& l : registry.safety_limits()) limit_width = std::max(limit_width, l.name.size());
  for (const auto& l : registry.safety_limits())
    std::cout << fmt::format("    {:<{}}  default {}: {}\n", l.name, limit_width,
                             exec::format_double(l.default_value), l.meaning);
  std::cout << "\nValue types: ";
  bool first = true;
  for (const auto* v : exec::builtin_value_types()) {
    std::cout << (first ? "" : ", ") << v->name;
    first = false;
  }
  std::cout << ".\n";
  return kExitSuccess;
}

const Command nodes_cmd{"nodes", "List every node type with its parameters",
                        [](CLI::App&) { return [] { return run_nodes(); }; }};

}  // namespace
}  // namespace dock6d::cli
