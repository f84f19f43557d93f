// Running the dock6d command from the CLI tests: exit code and the whole
// output (stdout and stderr), optionally from another folder.
#pragma once

#include <string>

#include "tests/support/dock6d_cli.hpp"

namespace dock6d::testing {

using CliRun = ShellRun;

inline CliRun dock6d_in(const std::string& dir, const std::string& args) {
  return run_shell((dir.empty() ? "" : "cd '" + dir + "' && ") + std::string(DOCK6D_BINARY) + " " +
                   args);
}

inline CliRun dock6d_cli(const std::string& args) { return dock6d_in("", args); }

}  // namespace dock6d::testing
