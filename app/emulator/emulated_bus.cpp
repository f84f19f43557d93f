// The modules' side of the bus; see emulated_bus.hpp.
#include "app/emulator/emulated_bus.hpp"

namespace dock6d::tools::emulator {

namespace bus = world::hardware::bus;

namespace {
constexpr std::uint8_t kWheelId = 1;
constexpr std::uint8_t kFirstArmId = 2;
}  // namespace

EmulatedBus::EmulatedBus(world::Robot& robot, std::uint16_t port, LinkFaults faults,
                         double telemetry_period_s)
    : robot_(robot),
      acceptor_(io_, {asio::ip::make_address("127.0.0.1"), port}),
      faults_(faults),
      rng_(faults.seed),
      telemetry_period_s_(telemetry_period_s) {
  port_ = acceptor_.local_endpoint().port();
  acceptor_.non_blocking(true);
  target_rad_ = robot_.joint_positions();
  speed_rad_s_ = Eigen::VectorXd::Zero(target_rad_.size());
}

bus::Topology EmulatedBus::topology() const {
  bus::Topology t;
  t.links.push_back({kWheelId, bus::ModuleKind::kWheel, 0, 0, bus::kHostId, 0});
  const auto& chain = robot_.chain();
  std::uint8_t parent = bus::kHostId;
  for (std::size_t i = 0; i < chain.modules.size(); ++i) {
    const auto id = static_cast<std::uint8_t>(kFirstArmId + i);
    // An aggregated module hangs by the dock it was latched with (its top
    // dock, B: the chain holds it reversed).
    const std::uint8_t dock = (aggregated_ && i + 1 == chain.modules.size()) ? 1 : 0;
    t.links.push_back({id, bus::ModuleKind::kArm, static_cast<std::uint8_t>(chain.modules[i].dof()),
                       dock, parent, 1});
    parent = id;
  }
  if (latched_ && !aggregated_) {
    const auto id = static_cast<std::uint8_t>(kFirstArmId + chain.modules.size());
    t.links.push_back({id, bus::ModuleKind::kHeld, 3, 1, parent, 1});
  }
  return t;
}

void EmulatedBus::send(std::uint8_t module, const bus::Message& m, double now_s) {
  if (!client_) return;
  std::vector<std::uint8_t> bytes = bus::encode_message(module, ++sequence_, m);
  std::uniform_real_distribution<double> u(0, 1);
  if (faults_.drop > 0 && u(rng_) < faults_.drop) {
    ++stats_.dropped;
    return;
  }
  if (faults_.corrupt > 0 && u(rng_) < faults_.corrupt) {
    std::uniform_int_distribution<std::size_t> at(1, bytes.size() - 1);
    bytes[at(rng_)] ^= 0x5A;
    ++stats_.corrupted;
  }
  pending_.push_back({now_s + faults_.delay_s, std::move(bytes)});
}

void EmulatedBus::drop_client() {
  if (client_) {
    std::error_code ignored;
    client_->close(ignored);
  }
  client_.reset();
  pending_.clear();
  write_buffer_.clear();
  reader_.reset();
}

void EmulatedBus::handle(const bus::Frame& f, const bus::Message& m, double now_s) {
  ++stats_.frames_in;
  const auto& chain = robot_.chain();
  if (std::holds_alternative<bus::Hello>(m)) {
    const auto& h = std::get<bus::Hello>(m);
    send(bus::kHostId,
         bus::HelloReply{bus::kProtocolMajor, bus::kProtocolMinor, h.major == bus::kProtocolMajor},
         now_s);
  } else if (std::holds_alternative<bus::Discover>(m)) {
    send(bus::kHostId, topology(), now_s);
  } else if (const auto* h = std::get_if<bus::Heartbeat>(&m)) {
    send(f.module == bus::kBroadcastId ? kWheelId : f.module,
         bus::HeartbeatReply{h->token, static_cast<std::uint32_t>(now_s * 1000)}, now_s);
  } else if (const auto* t = std::get_if<bus::JointTargets>(&m)) {
    const int module = f.module - kFirstArmId;
    if (module < 0 || module >= static_cast<int>(chain.modules.size())) return;
    int first = 0;
    for (int i = 0; i < module; ++i) first += chain.modules[i].dof();
    if (target_rad_.size() != chain.dof()) {  // the chain grew
      target_rad_ = robot_.joint_positions();
      speed_rad_s_ = Eigen::VectorXd::Zero(chain.dof());
    }
    for (int j = 0; j < chain.modules[module].dof() && j < static_cast<int>(t->joints.size());
         ++j) {
      target_rad_[first + j] = t->joints[j].position_rad;
      speed_rad_s_[first + j] = t->joints[j].speed_rad_s;
    }
    targets_changed_ = true;
  } else if (const auto* w = std::get_if<bus::WheelSpeed>(&m)) {
    robot_.command_wheel_speed(w->speed_rad_s);
  } else if (const auto* l = std::get_if<bus::Latch>(&m)) {
    robot_.command_latch(l->latch);
    latch_pending_ = l->latch;
  } else if (std::holds_alternative<bus::Aggregate>(m)) {
    std::string why;
    if (robot_.aggregate_latched_module(&why)) aggregated_ = true;
    target_rad_ = robot_.joint_positions();
    speed_rad_s_ = Eigen::VectorXd::Zero(target_rad_.size());
    send(bus::kHostId, topology(), now_s);
  }
}

void EmulatedBus::poll(double now_s) {
  // Link faults: the disconnect window.
  const bool down = faults_.disconnect_at_s >= 0 && now_s >= faults_.disconnect_at_s &&
                    now_s < faults_.disconnect_at_s + faults_.disconnect_s;
  if (down && !was_disconnected_) {
    ++stats_.disconnects;
    drop_client();
  }
  was_disconnected_ = down;
  // Accept (one host at a time; a new connection replaces the old).
  {
    auto s = std::make_unique<asio::ip::tcp::socket>(io_);
    std::error_code ec;
    acceptor_.accept(*s, ec);
    if (!ec) {
      if (down) {
        s->close(ec);
      } else {
        drop_client();
        s->non_blocking(true);
        s->set_option(asio::ip::tcp::no_delay(true), ec);
        client_ = std::move(s);
        ++stats_.connections;
      }
    }
  }
  if (!client_) return;
  // Read what is there.
  for (int guard = 0; guard < 64 && client_; ++guard) {
    std::uint8_t buf[4096];
    std::error_code ec;
    const std::size_t n = client_->read_some(asio::buffer(buf), ec);
    if (ec == asio::error::would_block) break;
    if (ec) {
      drop_client();
      return;
    }
    reader_.feed(std::span(buf, n),
                 [&](const bus::Frame& f, const bus::Message& m) { handle(f, m, now_s); });
  }
  if (!client_) return;
  if (targets_changed_) {
    robot_.command_joints_at(target_rad_, speed_rad_s_);
    targets_changed_ = false;
  }
  // Telemetry.
  const world::DockStatus dock = robot_.dock_status();
  if (latch_pending_) {
    send(static_cast<std::uint8_t>(kFirstArmId + robot_.chain().modules.size() - 1),
         bus::LatchResult{1, dock.latched, dock.latched ? "" : dock.message}, now_s);
    latch_pending_.reset();
  }
  if (dock.latched != latched_) {
    latched_ = dock.latched;
    send(bus::kHostId, topology(), now_s);
  }
  if (now_s >= next_telemetry_s_) {
    next_telemetry_s_ = now_s + telemetry_period_s_;
    const auto t_ms = static_cast<std::uint32_t>(now_s * 1000);
    send(kWheelId, bus::WheelState{t_ms, robot_.wheel_speed()}, now_s);
    const Eigen::VectorXd q = robot_.joint_positions();
    const auto& chain = robot_.chain();
    int at = 0;
    for (std::size_t i = 0; i < chain.modules.size(); ++i) {
      bus::ModuleState s;
      s.time_ms = t_ms;
      for (int j = 0; j < chain.modules[i].dof() && at < q.size(); ++j)
        s.joint_rad.push_back(q[at++]);
      if (i + 1 == chain.modules.size()) s.dock_b = {dock.latched, dock.contact};
      send(static_cast<std::uint8_t>(kFirstArmId + i), s, now_s);
    }
  }
  // Write what is due.
  while (!pending_.empty() && pending_.front().due_s <= now_s) {
    write_buffer_.insert(write_buffer_.end(), pending_.front().bytes.begin(),
                         pending_.front().bytes.end());
    pending_.pop_front();
    ++stats_.frames_out;
  }
  if (!write_buffer_.empty()) {
    std::error_code ec;
    const std::size_t n = client_->write_some(asio::buffer(write_buffer_), ec);
    if (ec && ec != asio::error::would_block) {
      drop_client();
      return;
    }
    write_buffer_.erase(write_buffer_.begin(),
                        write_buffer_.begin() + static_cast<std::ptrdiff_t>(n));
    if (write_buffer_.size() > (1u << 20)) drop_client();  // a host that stopped reading
  }
}

}  // namespace dock6d::tools::emulator
