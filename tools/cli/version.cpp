// `dock6d version` (and `dock6d --version`): the version, git commit and build type.
#include <iostream>

#include "app/provenance.hpp"
#include "tools/cli/command.hpp"

namespace {
const dock6d::cli::Command version_cmd{"version", "Print dock6d's version", [](CLI::App&) {
                                         return [] {
                                           std::cout << dock6d::tools::version_line() << "\n";
                                           return dock6d::cli::kExitSuccess;
                                         };
                                       }};
}  // namespace
