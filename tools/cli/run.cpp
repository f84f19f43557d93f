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
  std::string mission;
  std::string out;
  std::uint64_t seed = 0;
  bool seed_given = false;
  std::uint64_t build_seed = 0;
  bool build_seed_given = false;
  // Robot missions (app/mission_run.hpp):
  std::string world, scenario, faults, noise;
  bool video = false;
  // The hardware backend (app/hardware_run.hpp):
  std::string robot = "sim", bus, camera, hardware, calibration, servo_bus;
};

int run_mission(const RunArgs& a) {
  namespace fs = std::filesystem;
  // A run without --out would leave nothing to read (and no video): refused.
  if (a.out.empty()) {
    std::cerr << "dock6d run: --out DIR is required (the folder for summary.json, trace.jsonl, "
                 "counts.jsonl, tree.txt, telemetry.csv and, with --video, video.mp4)\n";
    return kExitBadInput;
  }
  if (a.robot == "hardware") {
    if (a.bus.empty()) {
      std::cerr
          << "dock6d run: --robot hardware needs --bus tcp://HOST:PORT|serial:DEVICE[@BAUD]\n";
      return kExitBadInput;
    }
    tools::HardwareRunOptions o;
    o.mission = a.mission;
    o.out = a.out;
    o.world = a.world;
    o.bus = a.bus;
    o.camera = a.camera;
    o.servo_bus = a.servo_bus;
    o.hardware = a.hardware;
    o.calibration = a.calibration;
    return tools::run_hardware_mission(o);
  }
  // A mission with skill nodes runs in the robot world.
  if (tools::mission_uses_robot(a.mission) || !a.world.empty() || !a.scenario.empty()) {
    tools::MissionRunOptions o;
    o.mission = a.mission;
    o.out = a.out;
    o.world = a.world;
    o.scenario = a.scenario;
    o.faults = a.faults;
    o.calibration = a.calibration;
    o.noise = a.noise;
    o.video = a.video;
    if (a.seed_given) o.seed = a.seed;
    if (a.build_seed_given) o.build_seed = a.build_seed;
    return tools::run_robot_mission(o);
  }
  const auto wall_start = std::chrono::steady_clock::now();
  tools::RunSummary summary;
  summary.mission = a.mission;
  summary.mission_file = a.mission;
  tools::stamp_build(summary);
  summary.seed = a.seed;
  if (!a.out.empty()) {
    std::error_code ec;
    fs::create_directories(a.out, ec);
    if (ec) {
      std::cerr << "dock6d run: cannot create --out " << a.out << ": " << ec.message() << "\n";
      return kExitBadInput;
    }
  }
  const auto wall_s = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  };
  const auto write_summary = [&] {
    summary.wall_time_s = wall_s();
    if (!a.out.empty())
      tools::write_summary_json((fs::path(a.out) / "summary.json").string(), summary);
  };

  const exec::Registry registry = make_mission_registry();
  exec::LoadResult loaded = exec::load_mission_file(a.mission, registry);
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
  if (!a.out.empty()) {
    trace = std::make_unique<exec::JsonlTraceFile>((fs::path(a.out) / "trace.jsonl").string());
    if (!trace->is_open()) {
      std::cerr << "dock6d run: cannot write " << a.out << "/trace.jsonl\n";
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
  if (!a.out.empty()) {
    std::ofstream((fs::path(a.out) / "tree.txt").string()) << exec::render_ascii(tree.root());
    std::ofstream((fs::path(a.out) / "counts.jsonl").string()) << exec::counts_jsonl(tree.root());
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
      sub.add_option("mission", a->mission, "mission file")->required();
      sub.add_option("--out", a->out,
                     "folder for summary.json, trace.jsonl, counts.jsonl, tree.txt, "
                     "telemetry.csv (required)");
      auto* seed = sub.add_option("--seed", a->seed, "random seed (overrides the scenario's)")
                       ->check(seed_validator());
      sub.add_option("--world", a->world,
                     "world file (default: " + tools::data_dir() + "/worlds/default.yaml)");
      sub.add_option(
          "--scenario", a->scenario,
          "S.yaml[#NAME] (default: " + tools::data_dir() + "/scenarios/table1.yaml#C-1 near)");
      sub.add_option("--faults", a->faults, "fault file (missions/faults/)");
      sub.add_option("--noise", a->noise,
                     "noise profile overriding the scenario's (e.g. hardware_like)");
      sub.add_flag("--video", a->video, "write video.mp4 into --out");
      sub.add_option("--robot", a->robot, "sim (the ODE world) or hardware")
          ->check(CLI::IsMember({"sim", "hardware"}));
      sub.add_option("--bus", a->bus, "hardware: tcp://HOST:PORT or serial:DEVICE[@BAUD]");
      sub.add_option("--servo-bus", a->servo_bus,
                     "hardware: the Dynamixel bus (tcp://HOST:PORT or serial:DEVICE[@BAUD]) when "
                     "the hardware file maps joints to servos");
      sub.add_option("--camera", a->camera, "hardware: the camera's URL, file or device index");
      sub.add_option("--hardware", a->hardware,
                     "hardware file (default: <mission folder>/hardware/emulated.yaml)");
      sub.add_option("--calibration", a->calibration,
                     "calibration.yaml of `dock6d calibrate` (sim and hardware): the skills use "
                     "its intrinsics, camera mount, joint offsets and connections");
      auto* build_seed =
          sub.add_option("--build-seed", a->build_seed,
                         "sim: draws the robot's build errors (overrides the world file's)")
              ->check(seed_validator());
      return [a, seed, build_seed] {
        a->seed_given = seed->count() > 0;
        a->build_seed_given = build_seed->count() > 0;
        return run_mission(*a);
      };
    }};

}  // namespace
}  // namespace dock6d::cli
