// `dock6d run MISSION --robot hardware --bus URL --camera URL|DEVICE`: the
// same mission through the hardware backend (world/hardware/). The tree
// ticks on the robot's wall clock at its tick period; overruns (a tick that
// began late) go into trace.jsonl as events of the run loop:
// {"t":..,"node":"/run_loop","status":"RUNNING","overrun_s":..}.
// A module that stops answering ends the mission with failure_reason
// module_dead after the arm and the wheel are told to hold (stop safe).
//
// There is no ground truth on hardware: summary.json says docked from the
// dock's latch sensor and lifted when the mission succeeded latched; the
// emulator (`dock6d emulate --out`) judges an emulated run from its world.
// Exit codes as `dock6d run`: 0 success, 1 failure, 2 bad input.
#pragma once

#include <string>

namespace dock6d::tools {

struct HardwareRunOptions {
  std::string mission;
  std::string hardware;     // hardware file; empty: <mission folder>/hardware/emulated.yaml
  std::string world;        // the target's data sheet (tag, marker); empty: the default world
  std::string bus;          // tcp://HOST:PORT or serial:DEVICE[@BAUD]
  std::string camera;       // URL, file or device index
  std::string servo_bus;    // the Dynamixel bus when the hardware file maps joints to servos
  std::string calibration;  // calibration.yaml of `dock6d calibrate` (app/calibrated_robot.hpp)
  std::string out;
  bool quiet = false;
  double telemetry_period_s = 0.05;
};

int run_hardware_mission(const HardwareRunOptions& options);

}  // namespace dock6d::tools
