// `dock6d emulate`; see emulator.hpp.
#include "app/emulator/emulator.hpp"

#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <iostream>
#include <thread>

#include "app/emulator/emulated_dynamixel.hpp"
#include "app/emulator/mjpeg_server.hpp"
#include "app/evaluator.hpp"
#include "app/interrupt_guard.hpp"
#include "app/mission_run.hpp"
#include "app/results.hpp"
#include "app/scenario.hpp"
#include "world/sim/sim_world.hpp"

namespace dock6d::tools::emulator {
namespace {

namespace fs = std::filesystem;

}  // namespace

int run_emulator(const EmulatorOptions& o) {
  const auto wall_start = std::chrono::steady_clock::now();
  RunSummary summary;
  summary.mission = "emulate";
  const std::string scenario_spec =
      o.scenario.empty()
          ? (fs::path(o.missions_dir) / "scenarios" / "table1.yaml").string() + "#C-1 near"
          : o.scenario;
  const std::string world_file =
      o.world.empty() ? (fs::path(o.missions_dir) / "worlds" / "default.yaml").string() : o.world;
  std::unique_ptr<world::sim::SimWorld> world;
  std::uint64_t seed = 0;
  try {
    const ScenarioSelection sel = parse_scenario_selection(scenario_spec);
    const ScenarioFile file = load_scenario_file(sel.path);
    const Scenario scenario = select_scenario(file, sel.name);
    seed = o.seed.value_or(scenario.seed);
    summary.scenario = scenario.name;
    summary.category = scenario.category;
    summary.setting = scenario.setting;
    summary.seed = seed;
    const ResolvedScenario resolved = resolve_scenario(file, scenario, seed);
    summary.drawn_from = resolved.drawn_from;
    world::sim::WorldOptions opt = world::sim::load_world_options(world_file);
    apply_scenario(opt, resolved, o.noise, file.path);
    world = world::sim::SimWorld::create(opt);
  } catch (const std::exception& e) {
    std::cerr << "dock6d emulate: " << e.what() << "\n";
    return 2;
  }
  if (!o.out.empty()) {
    std::error_code ec;
    fs::create_directories(o.out, ec);
    if (ec) {
      std::cerr << "dock6d emulate: cannot create --out " << o.out << ": " << ec.message() << "\n";
      return 2;
    }
  }
  LinkFaults faults = o.faults;
  faults.seed = seed;
  std::unique_ptr<EmulatedBus> bus;
  std::unique_ptr<MjpegServer> camera;
  std::unique_ptr<EmulatedDynamixel> servos;
  try {
    if (o.servo_port >= 0)
      servos =
          std::make_unique<EmulatedDynamixel>(*world, static_cast<std::uint16_t>(o.servo_port));
    bus = std::make_unique<EmulatedBus>(*world, o.bus_port, faults, o.telemetry_period_s);
    camera = std::make_unique<MjpegServer>(o.camera_port);
  } catch (const std::exception& e) {
    std::cerr << "dock6d emulate: cannot listen: " << e.what() << "\n";
    return 2;
  }
  if (servos) std::cout << "servos: tcp://127.0.0.1:" << servos->port() << "\n";
  std::cout << "bus: tcp://127.0.0.1:" << bus->port() << "\n"
            << "camera: " << camera->url() << std::endl;

  InterruptGuard interrupt;

  Evaluator evaluator(*world);
  // The world's clock follows the wall clock: step in 2 ms slices while it
  // is behind, serve the bus between slices.
  const auto t0 = std::chrono::steady_clock::now();
  double behind_max_s = 0;
  while (!interrupt.requested()) {
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (o.duration_s > 0 && wall >= o.duration_s) break;
    bus->poll(world->now());
    if (servos) servos->poll();
    if (world->now() < wall) {
      world->wait(0.002);
      evaluator.observe();
      if (auto frame = world->camera_frame()) camera->publish(frame->image);
      behind_max_s = std::max(behind_max_s, wall - world->now());
    } else {
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
  }
  const Verdict v = evaluator.verdict();
  summary.sim_time_s = world->now();
  summary.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  summary.docked = v.docked;
  summary.lifted = v.lifted;
  summary.dock_error_mm = v.dock_error_mm;
  summary.dock_error_deg = v.dock_error_deg;
  summary.time_to_dock_s = v.time_docked_s;
  summary.interrupted = interrupt.requested();
  summary.status = v.success() ? "success" : "failure";
  summary.failure_reason = v.success() ? "" : v.failure_reason();
  if (!v.success()) summary.failure_message = "the evaluator found: " + v.failure_reason();
  if (!o.out.empty()) write_summary_json((fs::path(o.out) / "summary.json").string(), summary);
  const auto& s = bus->stats();
  std::cout << fmt::format(
      "emulate: {}: docked {}, lifted {}, dock error {:.2f} mm {:.2f} deg; {:.1f} s; bus {} "
      "connections, {} frames in, {} out, {} dropped, {} corrupted, {} bad frames read; world "
      "at most {:.1f} ms behind the clock\n",
      summary.status, v.docked, v.lifted, v.dock_error_mm, v.dock_error_deg, summary.sim_time_s,
      s.connections, s.frames_in, s.frames_out, s.dropped, s.corrupted,
      bus->counters().bad_frames(), behind_max_s * 1000);
  return v.success() ? 0 : 1;
}

}  // namespace dock6d::tools::emulator
