// tools/cli/run.cpp and the run's provenance: --out is required, seeds are
// non-negative integers, a scenario spec names a file, a mission outside
// missions/ runs with the defaults, and summary.json records how the run
// was made.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>

#include "app/provenance.hpp"
#include "tests/support/dock6d_cli.hpp"
#include "tests/tools/cli/cli_run.hpp"

namespace dock6d::testing {
namespace {

namespace fs = std::filesystem;
const std::string kSrc = DOCK6D_SOURCE_DIR;
const std::string kDemo = kSrc + "/missions/demo_executive.yaml";
const std::string kDock = kSrc + "/missions/dock.yaml";

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

TEST(RunCommand, WithoutOutIsRefused) {
  const fs::path dir = scratch_path("run_cli", "no_out");
  fs::create_directories(dir);
  const CliRun r = dock6d_in(dir.string(), "run " + kDemo + " --video");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--out DIR is required"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(RunCommand, NegativeOrNonIntegerSeedIsRefused) {
  const fs::path out = scratch_path("run_cli", "seed");
  for (const char* seed : {"-3", "1.5", "1e3", "x", "18446744073709551616"}) {
    const CliRun r = dock6d_cli("run " + kDemo + " --out " + out.string() + " --seed " + seed);
    EXPECT_EQ(r.code, 2) << seed << ": " << r.out;
    EXPECT_NE(r.out.find("is not a seed"), std::string::npos) << r.out;
  }
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  const CliRun ok =
      dock6d_cli("run " + kDemo + " --out " + out.string() + " --seed 18446744073709551615");
  EXPECT_EQ(ok.code, 0) << ok.out;
  EXPECT_EQ(read_json(out / "summary.json")["seed"].get<std::uint64_t>(), 18446744073709551615ULL);
}

TEST(RunCommand, ScenarioWithoutAFileIsNamed) {
  const fs::path out = scratch_path("run_cli", "no_file");
  const CliRun r = dock6d_cli("run " + kDock + " --scenario '#C-1 far' --out " + out.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("--scenario '#C-1 far' names no scenario file before '#'"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(r.out.find(":1:1: cannot read"), std::string::npos) << r.out;
}

// A mission copied out of missions/ and run from another folder finds the
// default world and scenario (the faults file is missing on purpose, so the
// run stops, exit 2, right after they have been read).
TEST(RunCommand, MissionOutsideMissionsRunsWithTheDefaults) {
  const fs::path home = scratch_path("run_cli", "home");
  fs::create_directories(home / "my");
  fs::copy_file(kDock, home / "my" / "dock.yaml");
  const CliRun r =
      dock6d_in(home.string(), "run my/dock.yaml --out r --faults missing_faults.yaml");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(r.out.find("scenarios/table1.yaml:1:1:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("missing_faults.yaml"), std::string::npos) << r.out;
  const nlohmann::json s = read_json(home / "r" / "summary.json");
  EXPECT_EQ(s["failure_reason"], "invalid_faults");
  EXPECT_EQ(s["scenario"], "C-1 near");
  EXPECT_EQ(s["world_file"], tools::data_dir() + "/worlds/default.yaml");
  EXPECT_EQ(s["scenario_file"], tools::data_dir() + "/scenarios/table1.yaml");
  EXPECT_EQ(s["noise"], "ideal");
  EXPECT_EQ(s["noise_terms"]["intrinsics_error"], 0.0);
  EXPECT_EQ(s["faults_file"], "missing_faults.yaml");
  EXPECT_EQ(s["mission_file"], "my/dock.yaml");
  EXPECT_TRUE(fs::exists(tools::data_dir() + "/worlds/default.yaml"));
}

// Installed as <prefix>/bin/dock6d, the defaults come from
// <prefix>/share/dock6d/missions; when they cannot be read the message says
// which option gives another.
TEST(RunCommand, InstalledDataFolderAndDefaultsThatCannotBeRead) {
  const fs::path prefix = scratch_path("run_cli", "prefix");
  fs::create_directories(prefix / "bin");
  fs::create_directories(prefix / "share" / "dock6d" / "missions");
  fs::copy_file(DOCK6D_BINARY, prefix / "bin" / "dock6d");
  const std::string bin = (prefix / "bin" / "dock6d").string();
  const auto run = [&](const std::string& args) {
    const std::string cmd = bin + " " + args + " 2>&1";
    CliRun r;
    FILE* p = popen(cmd.c_str(), "r");
    char buf[4096];
    while (std::size_t n = fread(buf, 1, sizeof buf, p)) r.out.append(buf, n);
    const int status = pclose(p);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
  };
  const std::string out = (prefix / "r").string();
  const CliRun no_scenario = run("run " + kDock + " --out " + out);
  EXPECT_EQ(no_scenario.code, 2);
  EXPECT_NE(no_scenario.out.find((prefix / "share/dock6d/missions/scenarios/table1.yaml").string() +
                                 ":1:1: "),
            std::string::npos)
      << no_scenario.out;
  EXPECT_NE(no_scenario.out.find("(the default scenario; give one with --scenario S.yaml#NAME)"),
            std::string::npos)
      << no_scenario.out;
  const CliRun no_world = run("run " + kDock + " --scenario '" + kSrc +
                              "/missions/scenarios/table1.yaml#C-1 far' --out " + out);
  EXPECT_EQ(no_world.code, 2);
  EXPECT_NE(no_world.out.find("(the default world; give one with --world W.yaml)"),
            std::string::npos)
      << no_world.out;
  // With the data installed (the world file names the model files relative to
  // itself: share/dock6d/world/data), the defaults are read from there.
  fs::remove(prefix / "share" / "dock6d" / "missions");
  fs::create_directory_symlink(kSrc + "/missions", prefix / "share" / "dock6d" / "missions");
  fs::create_directory_symlink(kSrc + "/world", prefix / "share" / "dock6d" / "world");
  const CliRun ok = run("run " + kDock + " --faults missing.yaml --out " + out);
  EXPECT_EQ(ok.code, 2) << ok.out;  // the missing faults file, after the defaults were read
  const nlohmann::json s = read_json(prefix / "r" / "summary.json");
  EXPECT_EQ(s["failure_reason"], "invalid_faults");
  EXPECT_EQ(s["world_file"], (prefix / "share/dock6d/missions/worlds/default.yaml").string());
}

TEST(RunCommand, SummaryRecordsHowTheRunWasMade) {
  const fs::path out = scratch_path("run_cli", "provenance");
  ASSERT_EQ(dock6d_cli("run " + kDemo + " --out " + out.string()).code, 0);
  const nlohmann::json s = read_json(out / "summary.json");
  EXPECT_EQ(s["mission"], "demo-executive");  // the old fields keep their values
  EXPECT_EQ(s["status"], "success");
  EXPECT_EQ(s["mission_file"], kDemo);
  EXPECT_TRUE(std::regex_match(s["tree_hash"].get<std::string>(), std::regex("[0-9a-f]{16}")))
      << s["tree_hash"];
  EXPECT_EQ(s["dock6d_version"], tools::build_info().version);
  EXPECT_EQ(s["git_commit"], tools::build_info().git_commit);
  EXPECT_FALSE(s["git_commit"].get<std::string>().empty());
  EXPECT_EQ(s["build_type"], tools::build_info().build_type);
  // counts.jsonl: a line per node, the root first.
  const std::string counts = read_text(out / "counts.jsonl");
  EXPECT_EQ(counts.rfind("{\"node\":\"/sequence\",\"ticks\":", 0), 0u) << counts;
}

}  // namespace
}  // namespace dock6d::testing
