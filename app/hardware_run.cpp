// `dock6d run --robot hardware`; see hardware_run.hpp.
#include "app/hardware_run.hpp"

#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "app/calibrated_robot.hpp"
#include "app/evaluator.hpp"
#include "app/interrupt_guard.hpp"
#include "app/mission_run.hpp"
#include "app/results.hpp"
#include "app/robot_clock.hpp"
#include "app/safety_envelope.hpp"
#include "executive/loader.hpp"
#include "executive/trace.hpp"
#include "executive/value.hpp"
#include "world/hardware/hardware_robot.hpp"
#include "world/sim/world_options.hpp"

namespace dock6d::tools {
namespace {

namespace fs = std::filesystem;
namespace hw = world::hardware;

std::string mission_folder(const std::string& mission) {
  const fs::path p = fs::path(mission).parent_path();
  return p.empty() ? "." : p.string();
}

}  // namespace

int run_hardware_mission(const HardwareRunOptions& o) {
  const auto wall_start = std::chrono::steady_clock::now();
  RunSummary summary;
  summary.mission = o.mission;
  summary.scenario = "hardware";
  const bool write = !o.out.empty();
  if (write) {
    std::error_code ec;
    fs::create_directories(o.out, ec);
    if (ec) {
      std::cerr << "dock6d run: cannot create --out " << o.out << ": " << ec.message() << "\n";
      return 2;
    }
  }
  const auto write_summary = [&] {
    summary.wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    if (write) write_summary_json((fs::path(o.out) / "summary.json").string(), summary);
  };
  const auto fail_input = [&](const std::string& reason, const std::string& message, int code) {
    std::cerr << "dock6d run: " << message << "\n";
    summary.status = code == 2 ? "error" : "failure";
    summary.failure_reason = reason;
    summary.failure_message = message.substr(0, message.find('\n'));
    write_summary();
    return code;
  };

  std::string why;
  const auto address = hw::parse_bus_address(o.bus, &why);
  if (!address) return fail_input("invalid_bus", why, 2);
  hw::HardwareSpec spec;
  SafetyLimits robot_limits;  // the hardware file's `safety:` on the defaults
  skills::TargetModuleInfo target;
  try {
    spec = hw::load_hardware_file(
        o.hardware.empty()
            ? (fs::path(mission_folder(o.mission)) / "hardware" / "emulated.yaml").string()
            : o.hardware);
    // The target's data sheet (where its tag and marker are printed) from the world file.
    target = target_info(
        world::sim::load_world_options(o.world.empty() ? default_world_for(o.mission) : o.world)
            .target_module);
    robot_limits = with_named_limits({}, spec.safety);
  } catch (const std::exception& e) {
    return fail_input("invalid_hardware", e.what(), 2);
  }

  skills::SkillContext context;
  const exec::Registry registry = make_robot_registry(context);
  exec::LoadResult loaded = exec::load_mission_file(o.mission, registry);
  if (!loaded.ok()) return fail_input("invalid_mission", loaded.report(), 2);
  exec::Tree& tree = *loaded.tree;
  summary.mission = tree.mission();

  std::optional<hw::BusAddress> servo_address;
  if (!o.servo_bus.empty()) {
    servo_address = hw::parse_bus_address(o.servo_bus, &why);
    if (!servo_address) return fail_input("invalid_bus", why, 2);
  }
  auto robot = hw::HardwareRobot::connect(spec, *address, o.camera, &why, servo_address);
  if (!robot) {
    const bool dead = why.rfind("module_dead", 0) == 0;
    return fail_input(dead ? "module_dead" : "hardware_error", why, 1);
  }
  // The safety envelope (app/safety_envelope.hpp) on this backend too.
  // The robot's limits (the hardware file's `safety:`), under the mission's.
  SafetyEnvelope safe(*robot, safety_limits_of(tree, robot_limits));
  // The skills see the robot through the calibration file, when given.
  // (--calibration, else the mission's `calibration:`).
  std::optional<CalibratedRobot> calibrated;
  const std::string calibration_file =
      o.calibration.empty() ? tree.calibration_file : o.calibration;
  if (!calibration_file.empty()) {
    summary.calibration_file = calibration_file;
    try {
      calibrated.emplace(safe, load_robot_calibration(calibration_file, *robot));
    } catch (const std::exception& e) {
      return fail_input("invalid_calibration", e.what(), 2);
    }
  }
  context.bind(calibrated ? static_cast<world::Robot&>(*calibrated) : safe, target);
  RobotClock clock(*robot, /*deterministic=*/false);  // the wall clock
  tree.set_clock(&clock);

  std::ofstream trace_file;
  std::unique_ptr<exec::JsonlTraceWriter> trace;
  TelemetryWriter telemetry;
  if (write) {
    trace_file.open((fs::path(o.out) / "trace.jsonl").string());
    trace = std::make_unique<exec::JsonlTraceWriter>(trace_file);
    tree.context().add_sink(trace.get());
    telemetry.open((fs::path(o.out) / "telemetry.csv").string(), robot->chain().dof() + 6);
  }
  if (o.quiet) tree.context().set_log([](std::string_view, const exec::Node&, std::string_view) {});

  InterruptGuard interrupt;

  const double tick = tree.tick_period_s;
  double next_telemetry = 0;
  std::uint64_t overruns_reported = 0;
  exec::Status status = exec::Status::kRunning;
  exec::FailureReason reason;
  const auto record = [&] {
    const auto& t = robot->timing();
    if (trace && t.overruns > overruns_reported) {
      overruns_reported = t.overruns;
      // A trace event of the run loop itself (not a node of the tree), so that
      // the trace readers (tree --trace, view) take it like any other line.
      trace_file << fmt::format(
          "{{\"t\":{},\"node\":\"/run_loop\",\"status\":\"RUNNING\",\"overrun_s\":{}}}\n",
          exec::format_double(robot->now()), exec::format_double(t.last_overrun_s));
    }
    if (write && robot->now() >= next_telemetry) {
      next_telemetry = robot->now() + o.telemetry_period_s;
      telemetry.row(robot->now(), 0.0, robot->wheel_speed(), robot->joint_positions(),
                    context.last_blob_error_px, Eigen::Vector3d::Zero());
    }
  };
  const auto stop_safe = [&] {
    // Hold the arm where it is and leave the wheel at its speed (stepping it
    // would kick the rig); commands go nowhere if the bus is gone.
    robot->command_joints(robot->joint_positions(), 0.0);
  };
  try {
    while (true) {
      status = tree.tick();
      if (exec::is_done(status)) break;
      if (interrupt.requested()) {
        tree.halt();
        status = exec::Status::kFailure;
        reason = {"interrupted", "stopped by a signal", ""};
        summary.interrupted = true;
        break;
      }
      for (const auto& e : safe.take_events())
        if (trace)
          trace_file << fmt::format(
              "{{\"t\":{},\"node\":\"/safety/{}\",\"status\":\"{}\",\"safety\":{}}}\n",
              exec::format_double(e.t_s), e.guard, e.stop ? "FAILURE" : "RUNNING",
              nlohmann::json(e.cause).dump());
      if (safe.stopped()) {
        tree.halt();
        const double until = robot->now() + 60;
        while (!safe.at_rest() && robot->now() < until && !interrupt.requested()) safe.wait(tick);
        status = exec::Status::kFailure;
        const std::string why = safe.stop_reason();
        reason = {"safety_stop: " + why.substr(0, why.find(':')), why, ""};
        break;
      }
      if (!robot->health().ok) {
        tree.halt();
        stop_safe();
        status = exec::Status::kFailure;
        reason = {robot->health().code, robot->health().message, ""};
        break;
      }
      if (robot->now() >= tree.max_time_s) {
        tree.halt();
        status = exec::Status::kFailure;
        reason = {"timeout", fmt::format("the mission did not finish within {} s", tree.max_time_s),
                  ""};
        break;
      }
      safe.wait(tick);
      record();
    }
    if (status == exec::Status::kFailure && reason.empty()) reason = tree.root().failure();
    if (status == exec::Status::kSuccess) {
      // Keep holding long enough for an evaluator's hold check.
      const double until = robot->now() + EvaluatorOptions{}.hold_s + 0.5;
      while (robot->now() < until && !interrupt.requested() && robot->health().ok) {
        robot->wait(0.02);
        record();
      }
    }
  } catch (const std::exception& e) {
    stop_safe();
    summary.sim_time_s = robot->now();
    return fail_input("exception", e.what(), 2);
  }
  telemetry.close();

  const world::DockStatus dock = robot->dock_status();
  summary.sim_time_s = robot->now();
  summary.docked = dock.latched;
  summary.lifted = status == exec::Status::kSuccess && dock.latched;
  if (status == exec::Status::kSuccess) {
    summary.status = "success";
  } else {
    summary.status = "failure";
    summary.failure_reason = reason.code.empty() ? "failure" : reason.code;
    summary.failure_message =
        reason.message + (reason.node.empty() ? "" : " (at " + reason.node + ")");
  }
  if (write)
    std::ofstream((fs::path(o.out) / "tree.txt").string()) << exec::render_ascii(tree.root());
  write_summary();
  const auto& t = robot->timing();
  const auto& b = robot->bus().stats();
  if (!o.quiet)
    std::cout << fmt::format(
        "mission '{}' on {} {}; {:.1f} s; {} overruns (max {:.1f} ms), {} reconnects, "
        "heartbeat round trip max {:.2f} ms, {} bad frames read\n",
        tree.mission(), address->to_string(),
        summary.status == "success"
            ? std::string("succeeded")
            : "failed: " + summary.failure_reason + ": " + summary.failure_message,
        summary.sim_time_s, t.overruns, t.max_overrun_s * 1000, b.reconnects,
        b.max_round_trip_s * 1000, robot->bus().counters().bad_frames());
  return summary.status == "success" ? 0 : 1;
}

}  // namespace dock6d::tools
