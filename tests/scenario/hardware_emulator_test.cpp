// The hardware path end to end on one machine: `dock6d emulate` plays the
// rig from the ODE world in real time on loopback (free ports, read from its
// output), `dock6d run missions/dock.yaml --robot hardware` docks through
// real sockets and real MJPEG decoding, and the emulator's ground-truth
// evaluator judges the run. Then the same with the bus cut for 1 s mid-run:
// the host reconnects and docks, or stops safe with module_dead; cut for
// 3 s (past the module timeout) it stops with module_dead; and the docking
// with the arm's joints on the emulated Dynamixel bus. Every
// process is bounded (the emulator by --duration-s and a kill on teardown,
// the run by `timeout`).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <regex>
#include <thread>

#include "app/results.hpp"
#include "tests/support/dock6d_cli.hpp"

namespace dock6d {
namespace {

namespace fs = std::filesystem;

class Emulator {
 public:
  Emulator(const fs::path& dir, std::vector<std::string> extra) : log_(dir / "emulate.log") {
    fs::create_directories(dir);
    const std::string missions = std::string(DOCK6D_SOURCE_DIR) + "/missions";
    std::vector<std::string> args = {DOCK6D_BINARY,  "emulate",
                                     "--world",      missions + "/worlds/default.yaml",
                                     "--scenario",   missions + "/scenarios/table1.yaml#C-1 near",
                                     "--out",        (dir / "emulator").string(),
                                     "--duration-s", "400"};
    args.insert(args.end(), extra.begin(), extra.end());
    pid_ = fork();
    if (pid_ == 0) {
      const int fd = open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(fd, 1);
      dup2(fd, 2);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    // Its two lines come once both servers listen.
    const std::regex bus_re("bus: (tcp://127\\.0\\.0\\.1:[0-9]+)");
    const std::regex cam_re("camera: (http://127\\.0\\.0\\.1:[0-9]+/\\S+)");
    const std::regex servo_re("servos: (tcp://127\\.0\\.0\\.1:[0-9]+)");
    for (int i = 0; i < 200 && (bus_.empty() || camera_.empty()); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {  // it gave up
        pid_ = -1;
        break;
      }
      const std::string text = testing::read_text(log_);
      std::smatch m;
      if (std::regex_search(text, m, bus_re)) bus_ = m[1];
      if (std::regex_search(text, m, cam_re)) camera_ = m[1];
      if (std::regex_search(text, m, servo_re)) servos_ = m[1];
    }
  }
  // Stops it (SIGTERM: it writes its evaluation) and returns its exit code.
  int stop() {
    if (pid_ <= 0) return -1;
    kill(pid_, SIGTERM);
    int status = 0;
    for (int i = 0; i < 200; ++i) {
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    kill(pid_, SIGKILL);
    waitpid(pid_, &status, 0);
    pid_ = -1;
    return -1;
  }
  ~Emulator() { stop(); }
  const std::string& bus() const { return bus_; }
  const std::string& camera() const { return camera_; }
  const std::string& servos() const { return servos_; }
  std::string log() const { return testing::read_text(log_); }

 private:
  fs::path log_;
  pid_t pid_ = -1;
  std::string bus_, camera_, servos_;
};

struct Outcome {
  int run_exit = -1;
  int emulator_exit = -1;
  tools::RunSummary run, judged;
  std::string run_log, emulator_log;
};

// `servos`: the arm's joints on the emulated Dynamixel bus.
Outcome dock_through_the_emulator(const std::string& name, std::vector<std::string> faults,
                                  bool servos = false) {
  if (servos) {
    faults.push_back("--servo-port");
    faults.push_back("0");
  }
  const fs::path dir = testing::scratch_path("hardware_emulator", name);
  Emulator emu(dir, std::move(faults));
  Outcome o;
  if (emu.bus().empty() || emu.camera().empty()) {
    o.emulator_log = emu.log();
    return o;
  }
  const std::string mission = std::string(DOCK6D_SOURCE_DIR) + "/missions/dock.yaml";
  o.run_exit =
      testing::run_dock6d("run " + mission + " --robot hardware --bus " + emu.bus() + " --camera " +
                              emu.camera() + " --out " + (dir / "run").string(),
                          dir / "run.log");
  o.emulator_exit = emu.stop();
  o.run_log = testing::read_text(dir / "run.log");
  o.emulator_log = emu.log();
  try {
    o.run = tools::read_summary_json((dir / "run" / "summary.json").string());
    o.judged = tools::read_summary_json((dir / "emulator" / "summary.json").string());
  } catch (const std::exception&) {
  }
  return o;
}

TEST(HardwareEmulator, DocksOnC1AndTheEmulatorJudgesItDockedAndLifted) {
  const Outcome o = dock_through_the_emulator("dock", {});
  ASSERT_EQ(o.run_exit, 0) << o.run_log << o.emulator_log;
  EXPECT_EQ(o.run.status, "success");
  EXPECT_TRUE(o.run.docked);
  EXPECT_EQ(o.emulator_exit, 0) << o.emulator_log;
  EXPECT_EQ(o.judged.scenario, "C-1 near");
  EXPECT_TRUE(o.judged.docked) << o.emulator_log;
  EXPECT_TRUE(o.judged.lifted) << o.emulator_log;
  EXPECT_LT(o.judged.dock_error_mm, 5.0);
  EXPECT_NE(o.emulator_log.find("0 bad frames read"), std::string::npos) << o.emulator_log;
}

TEST(HardwareEmulator, ABusCutOfOneSecondMidRunRecoversOrStopsSafe) {
  const Outcome o = dock_through_the_emulator(
      "disconnect", {"--link-disconnect-at-s", "20", "--link-disconnect-s", "1"});
  ASSERT_NE(o.run_exit, -1) << o.run_log << o.emulator_log;
  EXPECT_NE(o.emulator_log.find("bus 2 connections"), std::string::npos)
      << "the host did not reconnect:\n"
      << o.emulator_log;
  if (o.run_exit == 0) {
    EXPECT_NE(o.run_log.find("1 reconnects"), std::string::npos) << o.run_log;
    EXPECT_TRUE(o.judged.docked) << o.emulator_log;
    EXPECT_TRUE(o.judged.lifted) << o.emulator_log;
  } else {
    EXPECT_EQ(o.run_exit, 1) << o.run_log;
    EXPECT_EQ(o.run.failure_reason, "module_dead") << o.run_log;
    EXPECT_FALSE(o.judged.docked && !o.judged.lifted) << "left hanging half done";
  }
}

TEST(HardwareEmulator, ACutLongerThanTheModuleTimeoutStopsWithModuleDead) {
  // 3 s down against the hardware file's 1.5 s module timeout, during the search.
  const Outcome o = dock_through_the_emulator(
      "dead", {"--link-disconnect-at-s", "5", "--link-disconnect-s", "3"});
  EXPECT_EQ(o.run_exit, 1) << o.run_log;
  EXPECT_EQ(o.run.failure_reason, "module_dead") << o.run_log;
  EXPECT_NE(o.run.failure_message.find("has not answered"), std::string::npos);
  EXPECT_LT(o.run.sim_time_s, 15.0);  // it stopped, it did not hang on
  EXPECT_FALSE(o.judged.docked);
}

TEST(HardwareEmulator, DocksWithTheArmsJointsOnTheEmulatedDynamixelBus) {
  const Outcome o = dock_through_the_emulator("dynamixel", {}, true);
  ASSERT_EQ(o.run_exit, 0) << o.run_log << o.emulator_log;
  EXPECT_EQ(o.emulator_exit, 0) << o.emulator_log;
  EXPECT_TRUE(o.judged.docked) << o.emulator_log;
  EXPECT_TRUE(o.judged.lifted) << o.emulator_log;
  EXPECT_LT(o.judged.dock_error_mm, 5.0);
}

}  // namespace
}  // namespace dock6d
