// `dock6d run MISSION.yaml --out DIR [--seed N]`: runs a mission on a
// simulated clock and writes trace.jsonl, counts.jsonl, tree.txt and
// summary.json into --out (docs/outputs.md); without --out it is exit 2. This first version runs
// executive-only missions (built-in nodes); the robot world comes with the skills. Exit 0 success,
// 1 failure, 2 bad input.
#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "app/hardware_run.hpp"
#include "app/mission_run.hpp"
#include "app/provenance.hpp"
#include "app/results.hpp"
#include "executive/loader.hpp"
#include "executive/trace.hpp"
#include "tools/cli/command.hpp"
#include "tools/cli/mission_registry.hpp"

namespace dock6d::cli {
namespace {

struct RunArgs {
  tools::MissionRunOptions sim;        // robot missions in the ODE world (app/mission_run.hpp)
  tools::HardwareRunOptions hardware;  // --robot hardware (app/hardware_run.hpp)
  std::string robot = "sim";
  std::uint64_t seed = 0;        // the executive-only run's summary seed; sim.seed when given
  std::uint64_t build_seed = 0;  // sim.build_seed when given
};

int run_mission(const RunArgs& a) {
  namespace fs = std::filesystem;
  // A run without --out would leave nothing to read (and no video): refused.
  if (a.sim.out.empty()) {
    std::cerr << "dock6d run: --out DIR is required (the folder for summary.json, trace.jsonl, "
                 "counts.jsonl, tree.txt, telemetry.csv and, with --video, video.mp4)\n";
    return kExitBadInput;
  }
  if (a.robot == "hardware") {
    if (a.hardware.bus.empty()) {
      std::cerr
          << "dock6d run: --robot hardware needs --bus tcp://HOST:PORT|serial:DEVICE[@BAUD]\n";
      return kExitBadInput;
    }
    tools::HardwareRunOptions o = a.hardware;
    o.mission = a.sim.mission;
    o.world = a.sim.world;
    o.out = a.sim.out;
    o.calibration = a.sim.calibration;
    return tools::run_hardware_mission(o);
  }
  // A mission with skill nodes runs in the robot world.
  if (tools::mission_uses_robot(a.sim.mission) || !a.sim.world.empty() || !a.sim.scenario.empty()) {
    return tools::run_robot_mission(a.sim);
  }
  // An executive-only mission drives no robot: a fault plan or a video
  // would be silently ignored.
  if (!a.sim.faults.empty() || a.sim.video) {
    std::cerr << "dock6d run: " << a.sim.mission << " uses no robot (no skill node), so "
              << (a.sim.video ? "--video" : "--faults")
              << " has nothing to act on (expected a mission with skill nodes, see dock6d "
                 "nodes)\n";
    return kExitBadInput;
  }
  const auto wall_start = std::chrono::steady_clock::now();
  tools::RunSummary summary;
  summary.mission = a.sim.mission;
  summary.mission_file = a.sim.mission;
  tools::stamp_build(summary);
  summary.seed = a.seed;
  if (!a.sim.out.empty()) {
    std::error_code ec;
    fs::create_directories(a.sim.out, ec);
    if (ec) {
      std::cerr << "dock6d run: cannot create --out " << a.sim.out << ": " << ec.message() << "\n";
      return kExitBadInput;
    }
    tools::clear_run_outputs(a.sim.out);  // no older run's files beside this one's
  }
  const auto wall_s = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  };
  const auto write_summary = [&] {
    summary.wall_time_s = wall_s();
    if (!a.sim.out.empty())
      tools::write_summary_json((fs::path(a.sim.out) / "summary.json").string(), summary);
  };

  const exec::Registry registry = make_mission_registry();
  exec::LoadResult loaded = exec::load_mission_file(a.sim.mission, registry);
  if (!loaded.ok()) {
    std::cerr << loaded.report();
    summary.status = "error";
    summary.failure_reason = "invalid_mission";
    summary.failure_message = loaded.diagnostics.front().to_string();
    write_summary();
    return kExitBadInput;
  }
  exec::Tree& tree = *loaded.tree;
  summary.mission = tree.mission();
  summary.tree_hash = tools::tree_hash(tree.root());
  std::unique_ptr<exec::JsonlTraceFile> trace;
  if (!a.sim.out.empty()) {
    trace = std::make_unique<exec::JsonlTraceFile>((fs::path(a.sim.out) / "trace.jsonl").string());
    if (!trace->is_open()) {
      std::cerr << "dock6d run: cannot write " << a.sim.out << "/trace.jsonl\n";
      return kExitBadInput;
    }
    tree.context().add_sink(trace.get());
  }
  exec::RunResult result;
  try {
    result = exec::run_simulated(tree);
  } catch (const std::exception& e) {
    std::cerr << "dock6d run: error: " << e.what() << "\n";
    summary.status = "error";
    summary.failure_reason = "exception";
    summary.failure_message = e.what();
    write_summary();
    return kExitBadInput;
  }
  summary.sim_time_s = result.sim_time_s;
  if (result.status == exec::Status::kSuccess) {
    summary.status = "success";
  } else {
    summary.status = "failure";
    summary.failure_reason = result.reason.code;
    summary.failure_message = result.reason.message;
  }
  if (!a.sim.out.empty()) {
    std::ofstream((fs::path(a.sim.out) / "tree.txt").string()) << exec::render_ascii(tree.root());
    std::ofstream((fs::path(a.sim.out) / "counts.jsonl").string())
        << exec::counts_jsonl(tree.root());
  }
  write_summary();
  if (result.status == exec::Status::kSuccess) {
    std::cout << fmt::format("mission '{}' succeeded in {} s of mission time ({} ticks)\n",
                             tree.mission(), exec::format_double(result.sim_time_s), result.ticks);
    return kExitSuccess;
  }
  std::cout << fmt::format("mission '{}' failed: {}: {} (at {}, t = {} s)\n", tree.mission(),
                           result.reason.code, result.reason.message, result.reason.node,
                           exec::format_double(result.sim_time_s));
  return kExitFailure;
}

const Command run_cmd{
    "run", "Run a mission (simulated clock) and write its results", [](CLI::App& sub) {
      auto a = std::make_shared<RunArgs>();
      sub.add_option("mission", a->sim.mission, "mission file")->required();
      sub.add_option("--out", a->sim.out,
                     "folder for summary.json, trace.jsonl, counts.jsonl, tree.txt, "
                     "telemetry.csv (required)");
      auto* seed = sub.add_option("--seed", a->seed, "random seed (overrides the scenario's)")
                       ->check(seed_validator());
      sub.add_option("--world", a->sim.world,
                     "world file (default: " + tools::data_dir() + "/worlds/default.yaml)");
      sub.add_option(
          "--scenario", a->sim.scenario,
          "S.yaml[#NAME] (default: " + tools::data_dir() + "/scenarios/table1.yaml#C-1 near)");
      sub.add_option("--faults", a->sim.faults, "fault file (missions/faults/)");
      sub.add_option("--noise", a->sim.noise,
                     "noise profile overriding the scenario's (e.g. hardware_like)");
      sub.add_flag("--video", a->sim.video, "write video.mp4 into --out");
      sub.add_option("--robot", a->robot, "sim (the ODE world) or hardware")
          ->check(CLI::IsMember({"sim", "hardware"}));
      sub.add_option("--bus", a->hardware.bus, "hardware: tcp://HOST:PORT or serial:DEVICE[@BAUD]");
      sub.add_option("--servo-bus", a->hardware.servo_bus,
                     "hardware: the Dynamixel bus (tcp://HOST:PORT or serial:DEVICE[@BAUD]) when "
                     "the hardware file maps joints to servos");
      sub.add_option("--camera", a->hardware.camera,
                     "hardware: the camera's URL, file or device index");
      sub.add_option("--hardware", a->hardware.hardware,
                     "hardware file (default: <mission folder>/hardware/emulated.yaml)");
      sub.add_option("--calibration", a->sim.calibration,
                     "calibration.yaml of `dock6d calibrate` (sim and hardware): the skills use "
                     "its intrinsics, camera mount, joint offsets and connections");
      auto* build_seed =
          sub.add_option("--build-seed", a->build_seed,
                         "sim: draws the robot's build errors (overrides the world file's)")
              ->check(seed_validator());
      return [a, seed, build_seed] {
        if (seed->count() > 0) a->sim.seed = a->seed;
        if (build_seed->count() > 0) a->sim.build_seed = a->build_seed;
        return run_mission(*a);
      };
    }};

}  // namespace
}  // namespace dock6d::cli
