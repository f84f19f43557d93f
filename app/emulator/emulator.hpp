// `dock6d emulate`: the rig's modules played by the ODE world in real time,
// so that the hardware backend runs end to end on one machine. The world
// (world file + scenario + seed + noise, as `dock6d run` builds it) steps at
// the wall clock's pace; the module bus (world/hardware/PROTOCOL.md) is
// served on 127.0.0.1 by EmulatedBus, the arm camera as MJPEG over HTTP by
// MjpegServer. When it stops (SIGINT/SIGTERM or --duration-s) it judges the
// run from ground truth with the same evaluator as `dock6d run` and writes
// summary.json into --out.
//
// Once both servers listen it prints, one line each and flushed:
//   bus: tcp://127.0.0.1:PORT
//   camera: http://127.0.0.1:PORT2/camera.mjpg
// and, with a servo port, `servos: tcp://127.0.0.1:PORT3` (EmulatedDynamixel).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "app/emulator/emulated_bus.hpp"

namespace dock6d::tools::emulator {

struct EmulatorOptions {
  std::string world;     // empty: missions/worlds/default.yaml
  std::string scenario;  // S.yaml[#NAME]; empty: missions/scenarios/table1.yaml#C-1 near
  std::optional<std::uint64_t> seed;
  std::string noise;
  std::uint16_t bus_port = 0;     // 0: a free port
  std::uint16_t camera_port = 0;  // 0: a free port
  int servo_port = -1;            // the joints as Dynamixel servos too (0: a free port; -1: no)
  LinkFaults faults;
  std::string out;        // summary.json (empty: none)
  double duration_s = 0;  // 0: until a signal
  double telemetry_period_s = 0.01;
  std::string missions_dir = "missions";
};

// Runs until stopped; returns the exit code (0 the evaluator says docked and
// lifted, 1 it does not, 2 bad input).
int run_emulator(const EmulatorOptions& options);

}  // namespace dock6d::tools::emulator
