// The dock6d sub-commands of the executive: validate, tree, nodes, run —
// their output and exit codes (0 success, 1 mission failed, 2 bad input).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace {

namespace fs = std::filesystem;

struct Ran {
  int code;
  std::string out;  // stdout and stderr
};

Ran dock6d(const std::string& args) {
  const std::string cmd = std::string(DOCK6D_BINARY) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  while (std::size_t n = fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

const std::string kSrc = DOCK6D_SOURCE_DIR;
const std::string kDemo = kSrc + "/missions/demo_executive.yaml";
const std::string kData = kSrc + "/missions/testdata/";

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path temp_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("dock6d_cli_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  return d;
}

TEST(ValidateCommand, AcceptsTheDemoAndRejectsBrokenFilesWithEveryProblem) {
  const Ran ok = dock6d("validate " + kDemo);
  EXPECT_EQ(ok.code, 0) << ok.out;
  EXPECT_NE(ok.out.find("ok (mission 'demo-executive'"), std::string::npos) << ok.out;
  const Ran bad = dock6d("validate " + kDemo + " " + kData + "broken.yaml");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.out.find(kData + "broken.yaml:5:26: parameter 'duration_s' of 'wait' has the wrong "
                                 "type, got 'soon' (expected double)"),
            std::string::npos)
      << bad.out;
  EXPECT_NE(
      bad.out.find(kData + "broken.yaml:6:7: unknown node type 'serch' (expected a registered "
                           "node type; did you mean 'search'?)"),
      std::string::npos)
      << bad.out;
}

// The broken-mission corpus: one file per kind of refusal the executive's
// semantics add (missions/README.md), each with the message it must give.
TEST(ValidateCommand, RefusesEachBrokenMissionOfTheCorpusWithItsReason) {
  const std::pair<const char*, const char*> kCorpus[] = {
      {"reactive_two_running.yaml",
       "reactive_two_running.yaml:5:3: 'reactive_sequence' has 2 children that can return "
       "RUNNING (wait[1], wait[2])"},
      {"switch_cases.yaml",
       "switch_cases.yaml:7:3: 'switch' has 2 cases and 2 children (expected 3 children"},
      {"bad_conditions.yaml", "'on_success' of 'wait' writes string to 'looks', which holds int"},
      {"bad_conditions.yaml",
       "reference '{looks}' is an int entry, but 'success_if' of 'wait' is bool"},
      {"parallel_threshold.yaml",
       "parallel_threshold.yaml:5:3: parameter 'success_threshold' of 'parallel' has a bad value "
       "'-3' (expected 1 to 2, the number of children, or -1 to -2: -1 for all, -k for all but "
       "k-1)"},
  };
  for (const auto& [file, message] : kCorpus) {
    const Ran r = dock6d("validate " + kData + file);
    EXPECT_EQ(r.code, 2) << file;
    EXPECT_NE(r.out.find(message), std::string::npos) << file << ":\n" << r.out;
  }
}

TEST(ValidateCommand, ReportsIncludeCycles) {
  const Ran r = dock6d("validate " + kData + "cycle_a.yaml");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("subtree include cycle"), std::string::npos) << r.out;
}

TEST(TreeCommand, PrintsAsciiAndDot) {
  const Ran ascii = dock6d("tree " + kDemo);
  EXPECT_EQ(ascii.code, 0);
  EXPECT_EQ(ascii.out.rfind("sequence ", 0), 0u) << ascii.out;
  EXPECT_NE(ascii.out.find("|-- state_machine[1] initial=seek"), std::string::npos) << ascii.out;
  const Ran dot = dock6d("tree " + kDemo + " --format dot");
  EXPECT_EQ(dot.code, 0);
  EXPECT_EQ(dot.out.rfind("digraph \"demo-executive\" {", 0), 0u) << dot.out;
  EXPECT_EQ(dock6d("tree " + kDemo + " --format svg").code, 2);
  EXPECT_EQ(dock6d("tree " + kData + "broken.yaml").code, 2);
}

TEST(NodesCommand, ListsTypesWithTheirDeclaredParameters) {
  const Ran r = dock6d("nodes");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("wait (action): RUNNING until duration_s of mission time has passed\n"
                       "    duration_s  double, required, >= 0: seconds of the tree's clock\n"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("    attempts  int, default 3, >= 1: runs in all before failing"),
            std::string::npos);
  for (const char* t : {"sequence",
                        "sequence_with_memory",
                        "reactive_sequence",
                        "fallback",
                        "reactive_fallback",
                        "parallel",
                        "parallel_all",
                        "switch",
                        "state_machine",
                        "retry",
                        "repeat",
                        "timeout",
                        "delay",
                        "run_once",
                        "keep_running_until_failure",
                        "inverter",
                        "force_success",
                        "force_failure",
                        "recover",
                        "subtree",
                        "set",
                        "check",
                        "log",
                        "fail"})
    EXPECT_NE(r.out.find(std::string("\n") + t + " ("), std::string::npos) << t;
  // The new nodes with their parameters.
  for (const char* line :
       {"    failures_allowed  int, default 0, >= 0: children that may fail with it still "
        "succeeding",
        "    variable  any, required, a {reference}: the blackboard entry whose value picks the "
        "child",
        "    cases     string[], required: values, one per child; the last child is the default",
        "    delay_s  double, required, >= 0: seconds of the tree's clock before the child starts",
        "    then_skip  bool, default true: true: later ticks return SUCCESS; false: the child's "
        "first outcome",
        "    success_threshold  int, default -1: children that must succeed (-1: all, -k: all "
        "but k-1)"})
    EXPECT_NE(r.out.find(line), std::string::npos) << line << "\n" << r.out;
}

TEST(NodesCommand, ListsTheCodesEachNodeReturnsTheGeneralOnesAndTheConditionKeys) {
  const Ran r = dock6d("nodes");
  EXPECT_EQ(r.code, 0);
  for (const char* line :
       {"    fails with: marker_not_found, camera_silent, wheel_fault\n",  // search: no longer
                                                                           // timeout
        "    fails with: dock_miss, timeout\n",
        "    fails with: the value of code\n",  // fail
        "    success_if  \"{entry}\"", "    failure_if  \"{entry}\"",
        "    on_success  {entry: value, ...}", "    on_failure  {entry: value, ...}",
        "    safety_stop ", "    module_dead ", "    interrupted "})
    EXPECT_NE(r.out.find(line), std::string::npos) << line << "\n" << r.out;
  // The search node's block says marker_not_found.
  const auto search = r.out.find("\nsearch (action)");
  ASSERT_NE(search, std::string::npos);
  EXPECT_LT(r.out.find("fails with: marker_not_found", search), r.out.find("\nstow (", search));
}

TEST(RunCommand, FaultsOrVideoForAMissionWithoutARobotAreExitTwo) {
  const fs::path out = temp_dir("norobot");
  Ran r = dock6d("run " + kDemo + " --out " + out.string() + " --faults " + kSrc +
                 "/missions/faults/latch_failure.yaml");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("uses no robot"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--faults"), std::string::npos) << r.out;
  r = dock6d("run " + kDemo + " --out " + out.string() + " --video");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--video"), std::string::npos) << r.out;
  fs::remove_all(out);
}

TEST(RunCommand, ARunIntoAFolderWithOldResultsClearsThemFirst) {
  const fs::path out = temp_dir("reuse");
  fs::create_directories(out);
  std::ofstream(out / "telemetry.csv") << "old\n";
  std::ofstream(out / "video.mp4") << "old";
  std::ofstream(out / "notes.txt") << "mine";
  const Ran r = dock6d("run " + kData + "failing.yaml --out " + out.string());
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_FALSE(fs::exists(out / "telemetry.csv"));  // an executive-only run writes none
  EXPECT_FALSE(fs::exists(out / "video.mp4"));
  EXPECT_TRUE(fs::exists(out / "notes.txt"));  // not a result file: left alone
  EXPECT_TRUE(fs::exists(out / "trace.jsonl"));
  fs::remove_all(out);
}

TEST(RunCommand, RunsTheDemoAndWritesItsResults) {
  const fs::path out = temp_dir("demo");
  const Ran r = dock6d("run " + kDemo + " --out " + out.string() + " --seed 7");
  EXPECT_EQ(r.code, 0) << r.out;
  const auto summary = nlohmann::json::parse(read(out / "summary.json"));
  EXPECT_EQ(summary["mission"], "demo-executive");
  EXPECT_EQ(summary["status"], "success");
  EXPECT_EQ(summary["failure_reason"], "");
  EXPECT_EQ(summary["seed"], 7);
  EXPECT_DOUBLE_EQ(summary["sim_time_s"].get<double>(), 3.8);
  EXPECT_TRUE(summary["wall_time_s"].is_number());
  const std::string trace = read(out / "trace.jsonl");
  EXPECT_EQ(trace.rfind(R"({"t":0,"node":"/sequence/log[0]","status":"SUCCESS"})", 0), 0u) << trace;
  EXPECT_NE(read(out / "tree.txt").find("SUCCESS"), std::string::npos);
  // `dock6d tree --trace` shows the run's statuses: what tree.txt holds,
  // each line followed by the node's counts (counts.jsonl).
  const Ran replay = dock6d("tree " + kDemo + " --trace " + (out / "trace.jsonl").string());
  EXPECT_EQ(replay.code, 0) << replay.out;
  std::stringstream shown(replay.out), recorded(read(out / "tree.txt"));
  int lines = 0;
  for (std::string a, b; std::getline(recorded, b); ++lines) {
    ASSERT_TRUE(std::getline(shown, a)) << replay.out;
    while (!b.empty() && b.back() == ' ') b.pop_back();
    EXPECT_EQ(a.rfind(b, 0), 0u) << a << "\n" << b;
    EXPECT_NE(a.find(" ticks "), std::string::npos) << a;
  }
  EXPECT_GT(lines, 10);
  EXPECT_EQ(dock6d("tree " + kDemo + " --trace " + (out / "summary.json").string()).code, 2);
  // Deterministic: a second run writes the same trace, byte for byte.
  const fs::path again = temp_dir("again");
  EXPECT_EQ(dock6d("run " + kDemo + " --out " + again.string()).code, 0);
  EXPECT_EQ(read(again / "trace.jsonl"), trace);
  fs::remove_all(out);
  fs::remove_all(again);
}

TEST(RunCommand, AFailedMissionExitsOneWithItsReason) {
  const fs::path out = temp_dir("failing");
  const Ran r = dock6d("run " + kData + "failing.yaml --out " + out.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("mission 'failing' failed: target_lost: tag 3 left the view"),
            std::string::npos)
      << r.out;
  const auto summary = nlohmann::json::parse(read(out / "summary.json"));
  EXPECT_EQ(summary["status"], "failure");
  EXPECT_EQ(summary["failure_reason"], "target_lost");
  EXPECT_DOUBLE_EQ(summary["sim_time_s"].get<double>(), 0.2);
  fs::remove_all(out);
}

TEST(RunCommand, BadInputExitsTwo) {
  const fs::path out = temp_dir("broken");
  const Ran r = dock6d("run " + kData + "broken.yaml --out " + out.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("unknown node type 'serch'"), std::string::npos);
  EXPECT_EQ(nlohmann::json::parse(read(out / "summary.json"))["status"], "error");
  EXPECT_EQ(dock6d("run /nonexistent.yaml").code, 2);
  EXPECT_EQ(dock6d("run").code, 2);
  fs::remove_all(out);
}

}  // namespace
