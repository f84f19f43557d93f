// The host's end of the module bus: connects, shakes hands (Hello ->
// HelloReply, then Discover -> Topology), sends commands, reads telemetry
// into the latest state of each module, sends heartbeats, reconnects after
// a break, and says when a module stopped answering (`module_dead`). It
// never blocks past the deadline it is given.
//
//   BusClient bus(make_transport(address), {}, clock);
//   if (!bus.start(&why)) ...;                 // module_dead: nobody answered
//   bus.send(2, bus::JointTargets{...});
//   bus.poll_until(clock() + 0.02);            // read, heartbeat, reconnect until then
//   if (!bus.health().ok) ... bus.health().code == "module_dead"
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "world/hardware/bus_protocol.hpp"
#include "world/hardware/transport.hpp"

namespace dock6d::world::hardware {

struct BusClientOptions {
  double connect_timeout_s = 0.5;    // one connection attempt
  double handshake_timeout_s = 0.5;  // Hello -> HelloReply, Discover -> Topology
  double write_timeout_s = 0.05;     // one frame
  double heartbeat_period_s = 0.1;   // host -> broadcast
  double reconnect_period_s = 0.2;   // between attempts while the link is down
  double module_timeout_s = 1.5;     // a module not heard from this long is dead
};

struct ModuleView {
  bus::Link link;
  std::optional<bus::ModuleState> state;
  std::optional<bus::WheelState> wheel;
  double heard_s = 0;  // client clock when its last message came
};

struct BusHealth {
  bool ok = true;
  std::string code;     // "module_dead"
  std::string message;  // which module, for how long
};

struct BusStats {
  std::uint64_t sent = 0;
  std::uint64_t dropped_sends = 0;  // while the link was down
  std::uint64_t reconnects = 0;
  std::uint64_t heartbeat_replies = 0;
  double last_round_trip_s = 0;  // heartbeat -> reply
  double max_round_trip_s = 0;
};

class BusClient {
 public:
  // `clock` gives seconds (the robot's wall clock).
  BusClient(std::unique_ptr<Transport> transport, BusClientOptions options,
            std::function<double()> clock);

  // Connects and shakes hands within the options' timeouts. False with why
  // (the link, a refused version, or no topology).
  bool start(std::string* why);
  // Sends a frame now (a new sequence number); counted as dropped when the
  // link is down.
  void send(std::uint8_t module, const bus::Message& m);
  // Reads and dispatches until the clock reaches t_s; heartbeats, reconnects
  // and liveness checks on the way. Returns at t_s at the latest (plus one
  // transport timeout slice, a few ms).
  void poll_until(double t_s);

  const std::map<std::uint8_t, ModuleView>& modules() const { return modules_; }
  // The arm's modules from the base out (kind arm), as the topology says.
  std::vector<std::uint8_t> arm_modules() const;
  std::optional<std::uint8_t> wheel_module() const;
  // The latest latch outcome since the last call.
  std::optional<bus::LatchResult> take_latch_result();
  // Topology updates received so far (the chain growing shows here).
  std::uint64_t topology_updates() const { return topology_updates_; }

  BusHealth health() const { return health_; }
  bool link_up() const { return transport_->connected() && handshaken_; }
  const BusStats& stats() const { return stats_; }
  const bus::ReaderCounters& counters() const { return reader_.counters(); }
  const BusClientOptions& options() const { return options_; }

 private:
  bool handshake(std::string* why);
  void read_for(double slice_s);
  void on_message(const bus::Frame& f, const bus::Message& m);
  void check_liveness(double now);
  std::unique_ptr<Transport> transport_;
  BusClientOptions options_;
  std::function<double()> clock_;
  bus::FrameReader reader_;
  std::uint16_t sequence_ = 0;
  std::map<std::uint8_t, ModuleView> modules_;
  std::optional<bus::LatchResult> latch_result_;
  std::optional<bus::HelloReply> hello_reply_;
  std::uint64_t topology_updates_ = 0;
  bool handshaken_ = false;
  double next_heartbeat_s_ = 0;
  double next_reconnect_s_ = 0;
  double link_lost_s_ = -1;
  std::uint32_t heartbeat_token_ = 0;
  std::map<std::uint32_t, double> heartbeat_sent_s_;
  BusHealth health_;
  BusStats stats_;
};

}  // namespace dock6d::world::hardware
