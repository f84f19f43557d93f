// `dock6d tree MISSION [--format ascii|dot]`: the mission's tree as loaded.
#include <iostream>
#include <memory>

#include "executive/loader.hpp"
#include "executive/trace.hpp"
#include "tools/cli/command.hpp"
#include "tools/cli/mission_registry.hpp"

namespace dock6d::cli {
namespace {

struct TreeArgs {
  std::string mission;
  std::string format = "ascii";
};

int run_tree(const TreeArgs& a) {
  const exec::Registry registry = make_mission_registry();
  const exec::LoadResult r = exec::load_mission_file(a.mission, registry);
  if (!r.ok()) {
    std::cerr << r.report();
    return kExitBadInput;
  }
  if (a.format == "dot")
    std::cout << exec::render_dot(r.tree->root(), r.tree->mission());
  else
    std::cout << exec::render_ascii(r.tree->root());
  return kExitSuccess;
}

const Command tree_cmd{"tree", "Print a mission's tree (ASCII or Graphviz DOT)", [](CLI::App& sub) {
                         auto a = std::make_shared<TreeArgs>();
                         sub.add_option("mission", a->mission, "mission file")->required();
                         sub.add_option("--format", a->format, "ascii or dot")
                             ->check(CLI::IsMember({"ascii", "dot"}));
                         return [a] { return run_tree(*a); };
                       }};

}  // namespace
}  // namespace dock6d::cli
