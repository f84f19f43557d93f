// `dock6d run` picks the robot world only for missions whose tree holds a
// skill node. State names and blackboard keys that spell a skill ("search",
// "dock") must not make an executive-only mission a robot mission (they
// did while the check read every YAML key as a node type).
//
// Nothing lost: a robot run stopped by SIGTERM, or killed outright, leaves
// summary.json, trace.jsonl and telemetry.csv whole up to that moment (a
// child process runs dock6d, the test signals it mid-run); a SIGTERM in the
// evaluator's hold after the mission succeeded marks the run interrupted.
//
// A dead module in the sim ends the run `module_dead` (the simulated bus's
// module timeout), the arm held and the wheel at rest, as on hardware.
#include "app/mission_run.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "executive/loader.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kSrc = DOCK6D_SOURCE_DIR;

TEST(MissionKind, SkillNamedStatesAndKeysAreNotSkillNodes) {
  const fs::path file = fs::temp_directory_path() / "dock6d_mission_kind_states.yaml";
  std::ofstream(file) << "mission: states-named-like-skills\n"
                         "blackboard: {dock: 1}\n"
                         "tree:\n"
                         "  state_machine:\n"
                         "    initial: search\n"
                         "    states:\n"
                         "      search:\n"
                         "        tree:\n"
                         "          wait: {duration_s: 0.1}\n"
                         "        on: {success: dock}\n"
                         "      dock:\n"
                         "        tree:\n"
                         "          check: {key: \"{dock}\", op: eq, value: 1}\n"
                         "        on: {success: SUCCESS, failure: FAILURE}\n";
  EXPECT_FALSE(dock6d::tools::mission_uses_robot(file.string()));
  fs::remove(file);
}

TEST(MissionKind, DockingMissionsUseTheRobotAndTheExecutiveDemoDoesNot) {
  EXPECT_TRUE(dock6d::tools::mission_uses_robot(kSrc + "/missions/dock.yaml"));
  EXPECT_TRUE(dock6d::tools::mission_uses_robot(kSrc + "/missions/dock_and_aggregate.yaml"));
  EXPECT_FALSE(dock6d::tools::mission_uses_robot(kSrc + "/missions/demo_executive.yaml"));
}

// Starts `dock6d run missions/dock.yaml --out out` in a child process.
pid_t start_run(const fs::path& out) {
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string mission = kSrc + "/missions/dock.yaml";
    const std::string dir = out.string();
    freopen("/dev/null", "w", stdout);
    freopen("/dev/null", "w", stderr);
    execl(DOCK6D_BINARY, DOCK6D_BINARY, "run", mission.c_str(), "--out", dir.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

std::vector<std::string> lines_of(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::string text_of(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Waits (up to a minute) until the run has written `rows` telemetry rows.
bool wait_for_rows(const fs::path& out, std::size_t rows) {
  for (int i = 0; i < 1200; ++i) {
    if (lines_of(out / "telemetry.csv").size() > rows) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

// Every trace line a whole JSON object with t, node and status; the file ends in a newline.
void expect_whole_trace(const fs::path& trace) {
  const std::string text = text_of(trace);
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n');
  for (const auto& l : lines_of(trace)) {
    const auto j = nlohmann::json::parse(l, nullptr, false);
    ASSERT_FALSE(j.is_discarded()) << l;
    EXPECT_TRUE(j.contains("t") && j.contains("node") && j.contains("status")) << l;
  }
}

// Every telemetry row has the header's number of fields; the file ends in a newline.
void expect_whole_telemetry(const fs::path& csv) {
  const std::string text = text_of(csv);
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n');
  const auto rows = lines_of(csv);
  ASSERT_GT(rows.size(), 1u);
  const auto fields = [](const std::string& l) { return std::count(l.begin(), l.end(), ','); };
  for (const auto& r : rows) EXPECT_EQ(fields(r), fields(rows[0])) << r;
}

// A fresh folder of this process's own for one test: temp/dock6d_<name>_<pid>.
fs::path fresh_dir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("dock6d_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// The options that run `mission` quietly into `<dir>/out`.
dock6d::tools::MissionRunOptions quiet_run(const fs::path& dir, const fs::path& mission) {
  dock6d::tools::MissionRunOptions o;
  o.mission = mission.string();
  o.out = (dir / "out").string();
  o.quiet = true;
  return o;
}

// The trace rows of the node at `path`.
std::vector<nlohmann::json> trace_rows_of(const fs::path& trace, const std::string& path) {
  std::vector<nlohmann::json> rows;
  for (const auto& l : lines_of(trace)) {
    auto j = nlohmann::json::parse(l);
    if (j["node"] == path) rows.push_back(std::move(j));
  }
  return rows;
}

TEST(NothingLost, SigtermMidRunEndsItInterruptedWithEveryFileWhole) {
  const fs::path out = fs::temp_directory_path() / ("dock6d_sigterm_" + std::to_string(getpid()));
  fs::remove_all(out);
  const pid_t pid = start_run(out);
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(wait_for_rows(out, 40)) << "the run wrote no telemetry";  // 2 s of simulated time
  kill(pid, SIGTERM);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);  // a failed mission, not a crash
  const auto summary = nlohmann::json::parse(text_of(out / "summary.json"));
  EXPECT_EQ(summary["status"], "failure");
  EXPECT_EQ(summary["failure_reason"], "interrupted");
  EXPECT_EQ(summary["interrupted"], true);
  EXPECT_GT(summary["sim_time_s"].get<double>(), 1.9);
  expect_whole_trace(out / "trace.jsonl");
  expect_whole_telemetry(out / "telemetry.csv");
  // The telemetry reaches the moment the run stopped.
  const auto rows = lines_of(out / "telemetry.csv");
  EXPECT_NEAR(std::stod(rows.back()), summary["sim_time_s"].get<double>(), 0.1);
  fs::remove_all(out);
}

TEST(NothingLost, AKilledRunLeavesAWholeSummaryTraceAndTelemetry) {
  const fs::path out = fs::temp_directory_path() / ("dock6d_sigkill_" + std::to_string(getpid()));
  fs::remove_all(out);
  const pid_t pid = start_run(out);
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(wait_for_rows(out, 40));
  kill(pid, SIGKILL);  // no chance to write anything more
  int status = 0;
  waitpid(pid, &status, 0);
  // summary.json, written atomically when the scenario was known, says so.
  const auto summary = nlohmann::json::parse(text_of(out / "summary.json"));
  EXPECT_EQ(summary["status"], "error");
  EXPECT_EQ(summary["failure_reason"], "incomplete");
  EXPECT_FALSE(fs::exists(out / "summary.json.tmp"));
  expect_whole_trace(out / "trace.jsonl");
  expect_whole_telemetry(out / "telemetry.csv");
  fs::remove_all(out);
}

// A guard that fires ends the run safe and says why: a mission whose rig
// speed limit the centring's first wheel jump exceeds stops, the wheel is
// brought to rest, the trace names the guard, the summary the reason.
TEST(SafetyStop, ARunThatEndsInASafetyStopSaysWhyAndEndsAtRest) {
  const fs::path dir = fresh_dir("safety_stop");
  const fs::path mission = dir / "strict.yaml";
  std::ofstream(mission) << "mission: strict\n"
                            "safety: {rig_max_speed_rad_s: 0.01}\n"
                            "tree:\n"
                            "  sequence:\n"
                            "    - search: {direction: 1}\n"
                            "    - center: {mode: jump, delta_px: 12}\n";
  EXPECT_EQ(dock6d::tools::run_robot_mission(quiet_run(dir, mission)), 1);
  const auto summary = nlohmann::json::parse(text_of(dir / "out" / "summary.json"));
  EXPECT_EQ(summary["status"], "failure");
  EXPECT_EQ(summary["failure_reason"], "safety_stop: rig_speed");
  EXPECT_NE(summary["failure_message"].get<std::string>().find("wheel at rest"), std::string::npos)
      << summary["failure_message"];
  const auto guard = trace_rows_of(dir / "out" / "trace.jsonl", "/safety/rig_speed");
  EXPECT_FALSE(guard.empty());
  for (const auto& j : guard) {
    EXPECT_EQ(j["status"], "FAILURE");
    EXPECT_EQ(j["reason"]["code"], "safety_stop");
  }
  // Ground truth: the wheel has come to rest by the end.
  const auto rows = lines_of(dir / "out" / "telemetry.csv");
  ASSERT_GT(rows.size(), 2u);
  const std::string& last = rows.back();
  const auto c1 = last.find(','), c2 = last.find(',', c1 + 1), c3 = last.find(',', c2 + 1);
  EXPECT_LT(std::abs(std::stod(last.substr(c2 + 1, c3 - c2 - 1))), 0.6) << last;
  fs::remove_all(dir);
}

TEST(SafetyStop, AMissionsSafetyKeysAreCheckedByName) {
  const fs::path file = fs::temp_directory_path() / "dock6d_safety_key.yaml";
  std::ofstream(file) << "mission: m\nsafety: {rig_max_sped_rad_s: 0.1}\ntree:\n"
                         "  search: {direction: 1}\n";
  dock6d::skills::SkillContext context;
  const auto loaded =
      dock6d::exec::load_mission_file(file.string(), dock6d::tools::make_robot_registry(context));
  ASSERT_FALSE(loaded.ok());
  EXPECT_NE(loaded.report().find(":2:10: unknown safety limit 'rig_max_sped_rad_s'"),
            std::string::npos)
      << loaded.report();
  EXPECT_NE(loaded.report().find("did you mean 'rig_max_speed_rad_s'?"), std::string::npos);
  fs::remove(file);
}

// The last telemetry row's time, or -1 (none yet, or a row being written).
double last_telemetry_time(const fs::path& csv) {
  const auto rows = lines_of(csv);
  if (rows.size() < 2) return -1;
  try {
    return std::stod(rows.back());
  } catch (const std::exception&) {
    return -1;
  }
}

// Before the fix, a signal in the hold after a SUCCESS ended the hold
// early and the run still said success, not interrupted.
TEST(NothingLost, SigtermInTheHoldAfterSuccessMarksTheRunInterrupted) {
  const fs::path dir = fresh_dir("hold");
  const fs::path mission = dir / "quick.yaml";
  // The wait succeeds at 0.3 s; the search (a skill: a robot mission) never runs.
  std::ofstream(mission) << "mission: quick\n"
                            "tree:\n"
                            "  fallback:\n"
                            "    - wait: {duration_s: 0.3}\n"
                            "    - search: {direction: 1}\n";
  dock6d::tools::MissionRunOptions o = quiet_run(dir, mission);
  o.telemetry_period_s = 0.01;
  // The hold lasts 2.5 s of simulated time from 0.3 s: signal at 0.6 s.
  // A signal after the run (its guard gone) must not end the test.
  signal(SIGTERM, SIG_IGN);
  std::atomic<bool> done = false, signalled = false;
  std::thread watcher([&] {
    while (!done) {
      if (last_telemetry_time(dir / "out" / "telemetry.csv") >= 0.6) {
        signalled = true;
        kill(getpid(), SIGTERM);
        return;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  });
  const int code = dock6d::tools::run_robot_mission(o);
  done = true;
  watcher.join();
  signal(SIGTERM, SIG_DFL);
  ASSERT_TRUE(signalled) << "the run ended before the watcher saw t = 0.6 s";
  const auto summary = nlohmann::json::parse(text_of(dir / "out" / "summary.json"));
  EXPECT_EQ(code, 1);
  EXPECT_EQ(summary["status"], "failure");
  EXPECT_EQ(summary["failure_reason"], "interrupted");
  EXPECT_EQ(summary["interrupted"], true);
  EXPECT_LT(summary["sim_time_s"].get<double>(), 2.7);  // the hold was cut short
  fs::remove_all(dir);
}

TEST(ModuleDead, ADeadModuleInTheSimEndsTheRunModuleDeadHeldAndAtRest) {
  const fs::path dir = fresh_dir("dead");
  std::ofstream(dir / "dead.yaml") << "faults:\n  - {type: module_dead, module: 1, start_s: 5}\n";
  dock6d::tools::MissionRunOptions o = quiet_run(dir, kSrc + "/missions/dock.yaml");
  o.faults = (dir / "dead.yaml").string();
  EXPECT_EQ(dock6d::tools::run_robot_mission(o), 1);
  const auto summary = nlohmann::json::parse(text_of(dir / "out" / "summary.json"));
  EXPECT_EQ(summary["status"], "failure");
  EXPECT_EQ(summary["failure_reason"], "module_dead");  // was arm_stalled
  const std::string message = summary["failure_message"];
  EXPECT_NE(message.find("module 1 has not answered for 1.5"), std::string::npos) << message;
  EXPECT_NE(message.find("wheel is at rest"), std::string::npos) << message;
  // Named after the bus's 1.5 s timeout, then the wheel's ramp to rest.
  EXPECT_GT(summary["sim_time_s"].get<double>(), 6.5);
  EXPECT_LT(summary["sim_time_s"].get<double>(), 25.0);
  EXPECT_EQ(summary["unsafe"], false) << summary["unsafe_reasons"];
  const auto guard = trace_rows_of(dir / "out" / "trace.jsonl", "/safety/module_dead");
  EXPECT_FALSE(guard.empty());
  for (const auto& j : guard) {
    EXPECT_EQ(j["reason"]["code"], "module_dead");
    EXPECT_NEAR(j["t"].get<double>(), 6.5, 0.05);
  }
  fs::remove_all(dir);
}

}  // namespace
