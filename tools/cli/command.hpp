// The dock6d command is a set of sub-commands, each in its own file in
// tools/cli/ that registers itself with a static `Command` object:
//
//   static dock6d::cli::Command validate_cmd{"validate", "Check mission files",
//     [](CLI::App& sub) {
//       auto files = std::make_shared<std::vector<std::string>>();
//       sub.add_option("files", *files)->required();
//       return [files] { return run_validate(*files); };   // exit code
//     }};
//
// A name with a space makes a nested sub-command: "bench ik" and
// "bench sim" are both under "dock6d bench" (the parent is made on first use).
//
// The runner returns the process exit code: 0 success, 1 mission failed,
// 2 bad input or usage (DESIGN.md section 4).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace dock6d::cli {

inline constexpr int kExitSuccess = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;

using Runner = std::function<int()>;
using Setup = std::function<Runner(CLI::App& sub)>;

struct Command {
  Command(std::string name, std::string help, Setup setup);
};

struct RegisteredCommand {
  std::string name;
  std::string help;
  Setup setup;
};

// A seed: a non-negative integer of up to 20 digits that fits in 64 bits
// ("-3", "1.5", "1e3" are refused, where a plain unsigned read would take
// "-3" as 18446744073709551613).
inline CLI::Validator seed_validator() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        const bool digits =
            !s.empty() && s.size() <= 20 && s.find_first_not_of("0123456789") == std::string::npos;
        if (!digits || (s.size() == 20 && s > "18446744073709551615"))
          return "'" + s + "' is not a seed (expected an integer from 0 to 18446744073709551615)";
        return "";
      },
      "SEED");
}

// All registered sub-commands, sorted by name.
std::vector<RegisteredCommand>& registered_commands();

}  // namespace dock6d::cli
