// `dock6d emulate [--world W] [--scenario S#NAME] [--seed N] [--noise P]
// --bus tcp://127.0.0.1:PORT --camera-port PORT2 [--out DIR] [link faults]`:
// the ODE world in real time behind the module bus and an MJPEG camera, for
// `dock6d run --robot hardware` (app/emulator/emulator.hpp).
#include <iostream>
#include <memory>

#include "app/emulator/emulator.hpp"
#include "tools/cli/command.hpp"
#include "world/hardware/transport.hpp"

namespace dock6d::cli {
namespace {

struct EmulateArgs {
  tools::emulator::EmulatorOptions options;
  std::string bus = "tcp://127.0.0.1:0";
  std::uint64_t seed = 0;
  unsigned camera_port = 0;
  int servo_port = -1;
};

int emulate(EmulateArgs& a, bool seed_given) {
  std::string why;
  const auto address = world::hardware::parse_bus_address(a.bus, &why);
  if (!address && a.bus != "tcp://127.0.0.1:0") {
    std::cerr << "dock6d emulate: " << why << "\n";
    return kExitBadInput;
  }
  if (address &&
      (address->kind != world::hardware::BusAddress::Kind::kTcp || address->host != "127.0.0.1")) {
    std::cerr << "dock6d emulate: --bus must be tcp://127.0.0.1:PORT (loopback only)\n";
    return kExitBadInput;
  }
  a.options.bus_port = address ? address->port : 0;
  if (a.camera_port > 65535) {
    std::cerr << "dock6d emulate: --camera-port must be 0..65535\n";
    return kExitBadInput;
  }
  a.options.camera_port = static_cast<std::uint16_t>(a.camera_port);
  if (a.servo_port > 65535 || a.servo_port < -1) {
    std::cerr << "dock6d emulate: --servo-port must be 0..65535\n";
    return kExitBadInput;
  }
  a.options.servo_port = a.servo_port;
  if (seed_given) a.options.seed = a.seed;
  return tools::emulator::run_emulator(a.options);
}

const Command emulate_cmd{
    "emulate", "Play the rig's modules from the ODE world in real time (module bus + MJPEG camera)",
    [](CLI::App& sub) {
      auto a = std::make_shared<EmulateArgs>();
      auto& o = a->options;
      sub.add_option("--world", o.world, "world file (default: missions/worlds/default.yaml)");
      sub.add_option("--scenario", o.scenario,
                     "S.yaml[#NAME] (default: missions/scenarios/table1.yaml#C-1 near)");
      auto* seed = sub.add_option("--seed", a->seed, "random seed (overrides the scenario's)");
      sub.add_option("--noise", o.noise, "noise profile overriding the scenario's");
      sub.add_option("--bus", a->bus, "tcp://127.0.0.1:PORT to serve the module bus on (0: free)");
      sub.add_option("--camera-port", a->camera_port, "port of the MJPEG camera (0: free)");
      sub.add_option("--servo-port", a->servo_port,
                     "also serve the arm's joints as Dynamixel servos (Protocol 2.0) on this port "
                     "(0: free)");
      sub.add_option("--out", o.out, "folder for summary.json (the ground-truth evaluation)");
      sub.add_option("--duration-s", o.duration_s, "stop after this long (0: at SIGINT/SIGTERM)");
      sub.add_option("--link-drop", o.faults.drop, "probability a frame sent is lost");
      sub.add_option("--link-corrupt", o.faults.corrupt, "probability a frame sent is corrupted");
      sub.add_option("--link-delay-s", o.faults.delay_s, "every frame sent goes out this late");
      sub.add_option("--link-disconnect-at-s", o.faults.disconnect_at_s,
                     "the link goes down at this time");
      sub.add_option("--link-disconnect-s", o.faults.disconnect_s, "... for this long");
      return [a, seed] { return emulate(*a, seed->count() > 0); };
    }};

}  // namespace
}  // namespace dock6d::cli
