// The hardware file: what the host knows of the rig that the bus does not
// say. The arm's model (a chain file), the camera's nominal intrinsics, the
// rig's data sheet, the bus's timeouts and, when the arm's joints are
// Dynamixel servos, the mapping from joint to servo. Errors are
// world::io::YamlError (the strict reader) with file:line:column; unknown
// keys are errors.
//
//   hardware:
//     chain: ../../world/data/arm_2modules.yaml   # relative to this file
//     camera: {width_px: 640, height_px: 480, fx: 502.7, fy: 502.7, cx: 319.5, cy: 239.5,
//              distortion: [0, 0, 0, 0, 0]}
//     camera_timeout_s: 5          # the first frame must come within this
//     rig: {pivot_point_m: [-0.5, 0, -0.35], pivot_axis: [0, 0, 1],
//           wheel_inertia_kg_m2: 0.00256, wheel_max_speed_rad_s: 30}
//     bus: {module_timeout_s: 1.5, heartbeat_period_s: 0.1, connect_timeout_s: 0.5,
//           handshake_timeout_s: 0.5, reconnect_period_s: 0.2}
//     servos:                      # optional: the joints on a Dynamixel bus, in chain order
//       - {id: 1, direction: 1, zero_deg: 0, gear_ratio: 1}
//     safety: {rig_max_speed_rad_s: 0.15}   # optional: the safety envelope's limits for
//                                           # this robot (names: `dock6d nodes`, "Safety")
#pragma once

#include <string>
#include <vector>

#include "world/hardware/bus_client.hpp"
#include "world/model/chain.hpp"
#include "world/robot.hpp"

namespace dock6d::world::hardware {

// One joint on a Dynamixel servo: joint angle = direction * (servo angle -
// zero) / gear_ratio, the servo angle from its position (4096 a turn, 2048
// at the centre).
struct ServoMapping {
  int id = 1;
  int direction = 1;  // +1 or -1
  double zero_rad = 0;
  double gear_ratio = 1;  // servo turns per joint turn, > 0
};

// A limit of the hardware file's `safety:` key, by name, with where it is
// written; the app checks the name against the safety envelope's limits
// (app/safety_envelope.hpp), which this layer does not know.
struct NamedLimit {
  std::string name;
  double value = 0;
  std::string file;
  int line = 0, column = 0;
};

struct HardwareSpec {
  std::string path;
  model::Chain chain;
  CameraIntrinsics camera;
  double camera_timeout_s = 5;
  RigInfo rig;
  BusClientOptions bus;
  std::vector<ServoMapping> servos;  // empty: the joints are on the module bus
  std::vector<NamedLimit> safety;    // in file order; empty: the envelope's defaults
};

HardwareSpec load_hardware_file(const std::string& path);
HardwareSpec parse_hardware_file(const std::string& yaml_text, const std::string& file_label,
                                 const std::string& base_dir);

}  // namespace dock6d::world::hardware
