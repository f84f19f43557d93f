// Entry point of the dock6d command: builds the CLI11 app from the
// self-registered sub-commands and maps errors to exit code 2.
#include <algorithm>
#include <exception>
#include <iostream>
#include <map>

#include "tools/cli/command.hpp"

namespace dock6d::cli {

std::vector<RegisteredCommand>& registered_commands() {
  static std::vector<RegisteredCommand> commands;
  return commands;
}

Command::Command(std::string name, std::string help, Setup setup) {
  registered_commands().push_back({std::move(name), std::move(help), std::move(setup)});
}

}  // namespace dock6d::cli

int main(int argc, char** argv) {
  using namespace dock6d::cli;
  CLI::App app{"dock6d: mission executive for autonomous 6D docking of modular robots"};
  app.require_subcommand(1);
  auto& commands = registered_commands();
  std::sort(commands.begin(), commands.end(),
            [](const auto& a, const auto& b) { return a.name < b.name; });
  std::map<CLI::App*, Runner> runners;
  std::map<std::string, CLI::App*> parents;
  for (auto& c : commands) {
    CLI::App* parent = &app;
    std::string leaf = c.name;
    if (auto space = c.name.find(' '); space != std::string::npos) {
      const std::string group = c.name.substr(0, space);
      leaf = c.name.substr(space + 1);
      auto it = parents.find(group);
      if (it == parents.end()) {
        CLI::App* g = app.add_subcommand(group, group + " sub-commands");
        g->require_subcommand(1);
        it = parents.emplace(group, g).first;
      }
      parent = it->second;
    }
    CLI::App* sub = parent->add_subcommand(leaf, c.help);
    runners[sub] = c.setup(*sub);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  }
  for (auto& [sub, run] : runners) {
    if (sub->parsed()) {
      try {
        return run();
      } catch (const std::exception& e) {
        std::cerr << "dock6d " << sub->get_name() << ": error: " << e.what() << "\n";
        return kExitBadInput;
      }
    }
  }
  return kExitBadInput;
}
