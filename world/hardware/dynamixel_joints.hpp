// The arm's joints on a chain of Dynamixel X-series servos (Protocol 2.0,
// dynamixel_protocol.hpp): one Sync Write of Profile Velocity and Goal
// Position for the whole chain per command, one Sync Read of Moving ..
// Present Position for the whole chain per read, each joint mapped to its
// servo by the hardware file (id, direction, zero, gear ratio). Every
// exchange is bounded by its timeout; a servo that does not answer leaves
// its last reading and is counted.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "world/hardware/dynamixel_protocol.hpp"
#include "world/hardware/hardware_file.hpp"
#include "world/hardware/transport.hpp"

namespace dock6d::world::hardware {

// Servo position (pulses, 4096 a turn, 2048 at the centre) of a joint angle
// and back: servo angle = direction * joint * gear_ratio + zero.
std::int32_t servo_pulses(double joint_rad, const ServoMapping& m);
double joint_angle(std::int32_t pulses, const ServoMapping& m);
// Profile velocity units (0.229 rpm each) of a joint speed (>= 1: 0 means
// "as fast as it goes" to the servo).
std::uint32_t profile_velocity(double joint_speed_rad_s, const ServoMapping& m);

struct DynamixelStats {
  std::uint64_t sync_reads = 0;
  std::uint64_t missing_replies = 0;  // servos that did not answer a sync read in time
  std::uint64_t servo_errors = 0;     // status packets with the error byte set
};

class DynamixelJoints {
 public:
  DynamixelJoints(std::unique_ptr<Transport> transport, std::vector<ServoMapping> servos,
                  double reply_timeout_s = 0.02);
  // Connects, pings every servo and enables its torque; false with why.
  bool start(double timeout_s, std::string* why);
  // Targets and speeds in joint order (sizes = the servo count).
  void command(const Eigen::VectorXd& target_rad, const Eigen::VectorXd& speed_rad_s);
  // One sync read; true when every servo answered. Reconnects a dropped link.
  bool read();
  const Eigen::VectorXd& positions() const { return positions_; }
  bool moving(int joint) const { return moving_[joint]; }
  const DynamixelStats& stats() const { return stats_; }
  const dxl::ReaderCounters& counters() const { return reader_.counters(); }

 private:
  std::vector<dxl::Packet> exchange(const dxl::Packet& p, std::size_t replies, double timeout_s);
  std::unique_ptr<Transport> transport_;
  std::vector<ServoMapping> servos_;
  double reply_timeout_s_;
  dxl::PacketReader reader_;
  Eigen::VectorXd positions_;
  std::vector<bool> moving_;
  DynamixelStats stats_;
};

}  // namespace dock6d::world::hardware
