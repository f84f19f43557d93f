// Entry point of the dock6d command: builds the CLI11 app from the
// self-registered sub-commands and maps errors to exit code 2.
#include <algorithm>
#include <exception>
#include <iostream>
#include <map>

#include "app/provenance.hpp"
#include "executive/loader.hpp"
#include "tools/cli/command.hpp"

namespace dock6d::cli {
namespace {

// "" if `word` names a sub-command of `parent`, else the message for it:
// "dock6d: unknown sub-command 'frobnicate' (expected one of ...; did you mean ...?)".
std::string unknown_subcommand(const CLI::App& parent, const std::string& word,
                               const std::string& where) {
  std::vector<std::string> names;
  for (const CLI::App* sub : parent.get_subcommands({})) names.push_back(sub->get_name());
  if (std::find(names.begin(), names.end(), word) != names.end()) return "";
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  const std::string near = exec::did_you_mean(word, names);
  return where + ": unknown sub-command '" + word + "' (expected one of " + list +
         (near.empty() ? "" : "; did you mean '" + near + "'?") + ")";
}

}  // namespace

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
  app.set_version_flag("--version", dock6d::tools::version_line(), "Print dock6d's version");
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
  // CLI11 would answer an unknown sub-command with "A subcommand is
  // required"; name it instead (the first word that is not an option, and
  // the one after a group such as `bench`).
  if (argc > 1 && argv[1][0] != '-') {
    std::string error = unknown_subcommand(app, argv[1], "dock6d");
    if (error.empty()) {
      const auto it = parents.find(argv[1]);
      if (it != parents.end() && argc > 2 && argv[2][0] != '-')
        error = unknown_subcommand(*it->second, argv[2], std::string("dock6d ") + argv[1]);
    }
    if (!error.empty()) {
      std::cerr << error << "\nRun with --help for more information.\n";
      return kExitBadInput;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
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
