// The arm's joints as a chain of Dynamixel X-series servos (Protocol 2.0),
// played from a Robot: a TCP server on 127.0.0.1 where servo id k+1 is
// joint k (direction 1, zero 0, gear 1: missions/hardware/
// emulated_dynamixel.yaml maps them so). It answers Ping, Read, Write
// (torque enable), Sync Write of Profile Velocity + Goal Position and Sync
// Read of Moving .. Present Position. Single-threaded: `poll()` does what is
// ready and returns.
#pragma once

#include <Eigen/Core>
#include <asio.hpp>
#include <memory>

#include "world/hardware/dynamixel_protocol.hpp"
#include "world/robot.hpp"

namespace dock6d::tools::emulator {

class EmulatedDynamixel {
 public:
  EmulatedDynamixel(world::Robot& robot, std::uint16_t port);
  std::uint16_t port() const { return port_; }
  void poll();
  std::uint64_t packets_in() const { return packets_in_; }
  const world::hardware::dxl::ReaderCounters& counters() const { return reader_.counters(); }

 private:
  void handle(const world::hardware::dxl::Packet& p);
  std::vector<std::uint8_t> feedback(int joint) const;  // the 14 bytes at 122..135
  void reply(const world::hardware::dxl::Packet& p);
  world::Robot& robot_;
  asio::io_context io_;
  asio::ip::tcp::acceptor acceptor_;
  std::unique_ptr<asio::ip::tcp::socket> client_;
  std::uint16_t port_ = 0;
  world::hardware::dxl::PacketReader reader_;
  std::vector<std::uint8_t> out_;
  Eigen::VectorXd goal_rad_;
  std::uint64_t packets_in_ = 0;
};

}  // namespace dock6d::tools::emulator
