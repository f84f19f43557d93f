// A scripted module bus for the hardware tests: a TCP server on 127.0.0.1
// (a free port) with a wheel module and N arm modules of 3 joints, each
// joint moving to its target at the commanded speed, telemetry every 10 ms.
// It can fall silent (connection kept) or drop the connection, to test the
// host's timeouts and reconnection.
#pragma once

#include <asio.hpp>
#include <atomic>
#include <mutex>
#include <thread>
#include <vector>

#include "app/emulator/loopback_server.hpp"
#include "world/hardware/bus_protocol.hpp"

namespace dock6d::testing {

class FakeModuleBus {
 public:
  explicit FakeModuleBus(int arm_modules = 2);
  ~FakeModuleBus();
  std::uint16_t port() const { return server_.port(); }
  std::string url() const { return "tcp://127.0.0.1:" + std::to_string(server_.port()); }
  void set_silent(bool s) { silent_.store(s); }
  // Closes the current connection (the next one is accepted as usual).
  void drop_connection() { drop_.store(true); }
  void refuse_version(bool r) { refuse_.store(r); }
  double wheel_speed() const;
  std::vector<double> joints() const;
  int connections() const { return connections_.load(); }
  int latch_commands() const { return latch_commands_.load(); }

 private:
  void session(asio::ip::tcp::socket& s);
  tools::emulator::LoopbackServer server_;
  std::atomic<bool> silent_{false}, drop_{false}, refuse_{false};
  std::atomic<int> connections_{0}, latch_commands_{0};
  mutable std::mutex mutex_;
  int arm_modules_;
  std::vector<double> q_, target_, speed_;
  double wheel_ = 0;
  bool latched_ = false;
};

}  // namespace dock6d::testing
