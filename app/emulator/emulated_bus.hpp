// The modules' side of the module bus (world/hardware/PROTOCOL.md), played
// from a Robot (the ODE world): a TCP server on 127.0.0.1 that answers the
// handshake and discovery, turns commands into Robot calls and sends the
// modules' telemetry. Single-threaded: `poll()` does the socket work that is
// ready and returns. Link faults (drop, delay, corrupt, disconnect for a
// time) act on the frames it sends and on the connection.
#pragma once

#include <asio.hpp>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "world/hardware/bus_protocol.hpp"
#include "world/robot.hpp"

namespace dock6d::tools::emulator {

struct LinkFaults {
  double drop = 0;              // probability a sent frame is lost
  double corrupt = 0;           // probability a sent frame has a byte flipped
  double delay_s = 0;           // every sent frame goes out this late
  double disconnect_at_s = -1;  // the link goes down at this time (-1: never) ...
  double disconnect_s = 0;      // ... for this long (connections refused)
  std::uint64_t seed = 1;
};

struct EmulatedBusStats {
  std::uint64_t connections = 0;
  std::uint64_t frames_in = 0, frames_out = 0;
  std::uint64_t dropped = 0, corrupted = 0;
  std::uint64_t disconnects = 0;
};

class EmulatedBus {
 public:
  // Listens on 127.0.0.1:port (0: a free port); throws std::system_error.
  EmulatedBus(world::Robot& robot, std::uint16_t port, LinkFaults faults,
              double telemetry_period_s = 0.01);
  std::uint16_t port() const { return port_; }
  // Accepts, reads and handles commands, sends telemetry due at `now_s`
  // (the world's clock) and frames whose delay is over. Never blocks.
  void poll(double now_s);
  const EmulatedBusStats& stats() const { return stats_; }
  const world::hardware::bus::ReaderCounters& counters() const { return reader_.counters(); }

 private:
  void handle(const world::hardware::bus::Frame& f, const world::hardware::bus::Message& m,
              double now_s);
  void send(std::uint8_t module, const world::hardware::bus::Message& m, double now_s);
  world::hardware::bus::Topology topology() const;
  void drop_client();
  world::Robot& robot_;
  asio::io_context io_;
  asio::ip::tcp::acceptor acceptor_;
  std::unique_ptr<asio::ip::tcp::socket> client_;
  std::uint16_t port_ = 0;
  LinkFaults faults_;
  std::mt19937_64 rng_;
  double telemetry_period_s_;
  double next_telemetry_s_ = 0;
  world::hardware::bus::FrameReader reader_;
  std::uint16_t sequence_ = 0;
  struct Pending {
    double due_s;
    std::vector<std::uint8_t> bytes;
  };
  std::deque<Pending> pending_;
  std::vector<std::uint8_t> write_buffer_;
  Eigen::VectorXd target_rad_, speed_rad_s_;
  bool targets_changed_ = false;
  std::optional<bool> latch_pending_;  // a latch command waits for one step's outcome
  bool latched_ = false, aggregated_ = false;
  bool was_disconnected_ = false;
  EmulatedBusStats stats_;
};

}  // namespace dock6d::tools::emulator
