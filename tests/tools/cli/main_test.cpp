// tools/cli/main.cpp: `dock6d --version` prints the version, an unknown
// sub-command is named (with a did-you-mean), not "A subcommand is required".
#include <gtest/gtest.h>

#include "app/provenance.hpp"
#include "tests/tools/cli/cli_run.hpp"

namespace dock6d::testing {
namespace {

TEST(DockSixDMain, VersionFlagPrintsVersionCommitAndBuildType) {
  const CliRun r = dock6d_cli("--version");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out, tools::version_line() + "\n");
  EXPECT_EQ(r.out.rfind("dock6d " + tools::build_info().version + " (commit ", 0), 0u) << r.out;
  EXPECT_EQ(dock6d_cli("version").out, r.out);
}

TEST(DockSixDMain, UnknownSubcommandIsNamedWithDidYouMean) {
  const CliRun r = dock6d_cli("frobnicate");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("dock6d: unknown sub-command 'frobnicate' (expected one of "),
            std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find("A subcommand is required"), std::string::npos) << r.out;
  const CliRun typo = dock6d_cli("valdate x.yaml");
  EXPECT_EQ(typo.code, 2);
  EXPECT_NE(typo.out.find("did you mean 'validate'?"), std::string::npos) << typo.out;
  const CliRun nested = dock6d_cli("bench ikk");
  EXPECT_EQ(nested.code, 2);
  EXPECT_NE(nested.out.find("dock6d bench: unknown sub-command 'ikk'"), std::string::npos)
      << nested.out;
  EXPECT_NE(nested.out.find("did you mean 'ik'?"), std::string::npos) << nested.out;
}

}  // namespace
}  // namespace dock6d::testing
