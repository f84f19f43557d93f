// The host's end of the module bus; see bus_client.hpp.
#include "world/hardware/bus_client.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <thread>

namespace dock6d::world::hardware {

BusClient::BusClient(std::unique_ptr<Transport> transport, BusClientOptions options,
                     std::function<double()> clock)
    : transport_(std::move(transport)), options_(options), clock_(std::move(clock)) {}

void BusClient::send(std::uint8_t module, const bus::Message& m) {
  if (!transport_->connected()) {
    ++stats_.dropped_sends;
    return;
  }
  const auto bytes = bus::encode_message(module, ++sequence_, m);
  if (transport_->write_all(bytes, options_.write_timeout_s))
    ++stats_.sent;
  else
    ++stats_.dropped_sends;
}

void BusClient::read_for(double slice_s) {
  std::array<std::uint8_t, 4096> buffer{};
  const std::size_t n = transport_->read_some(buffer, slice_s);
  if (n == 0) return;
  reader_.feed(std::span(buffer.data(), n),
               [this](const bus::Frame& f, const bus::Message& m) { on_message(f, m); });
}

void BusClient::on_message(const bus::Frame& f, const bus::Message& m) {
  const double now = clock_();
  auto touch = [&]() -> ModuleView* {
    auto it = modules_.find(f.module);
    if (it == modules_.end()) return nullptr;  // not (yet) in the topology
    it->second.heard_s = now;
    return &it->second;
  };
  if (const auto* r = std::get_if<bus::HelloReply>(&m)) {
    hello_reply_ = *r;
  } else if (const auto* t = std::get_if<bus::Topology>(&m)) {
    std::map<std::uint8_t, ModuleView> next;
    for (const bus::Link& l : t->links) {
      ModuleView v;
      if (auto it = modules_.find(l.module); it != modules_.end()) v = it->second;
      v.link = l;
      v.heard_s = now;
      next[l.module] = v;
    }
    modules_ = std::move(next);
    ++topology_updates_;
  } else if (const auto* s = std::get_if<bus::ModuleState>(&m)) {
    if (ModuleView* v = touch()) v->state = *s;
  } else if (const auto* w = std::get_if<bus::WheelState>(&m)) {
    if (ModuleView* v = touch()) v->wheel = *w;
  } else if (const auto* l = std::get_if<bus::LatchResult>(&m)) {
    touch();
    latch_result_ = *l;
  } else if (const auto* h = std::get_if<bus::Heartbeat>(&m)) {
    touch();
    send(f.module, bus::HeartbeatReply{h->token, static_cast<std::uint32_t>(now * 1000)});
  } else if (const auto* hr = std::get_if<bus::HeartbeatReply>(&m)) {
    touch();
    if (auto it = heartbeat_sent_s_.find(hr->token); it != heartbeat_sent_s_.end()) {
      stats_.last_round_trip_s = now - it->second;
      stats_.max_round_trip_s = std::max(stats_.max_round_trip_s, stats_.last_round_trip_s);
      ++stats_.heartbeat_replies;
      heartbeat_sent_s_.erase(heartbeat_sent_s_.begin(), std::next(it));
    }
  }
}

bool BusClient::handshake(std::string* why) {
  reader_.reset();
  hello_reply_.reset();
  handshaken_ = false;
  const std::uint64_t topologies = topology_updates_;
  send(bus::kBroadcastId, bus::Hello{});
  send(bus::kBroadcastId, bus::Discover{});
  const double deadline = clock_() + options_.handshake_timeout_s;
  while (clock_() < deadline && transport_->connected() &&
         (!hello_reply_ || topology_updates_ == topologies))
    read_for(std::min(0.01, std::max(0.0, deadline - clock_())));
  if (!hello_reply_) {
    if (why) *why = "no answer to the version handshake from " + transport_->name();
    return false;
  }
  if (!hello_reply_->accepted || hello_reply_->major != bus::kProtocolMajor) {
    if (why)
      *why = "the bus speaks protocol " + std::to_string(hello_reply_->major) + "." +
             std::to_string(hello_reply_->minor) + ", this host " +
             std::to_string(bus::kProtocolMajor) + "." + std::to_string(bus::kProtocolMinor);
    return false;
  }
  if (topology_updates_ == topologies) {
    if (why) *why = "no topology from " + transport_->name();
    return false;
  }
  handshaken_ = true;
  return true;
}

bool BusClient::start(std::string* why) {
  if (!transport_->connect(options_.connect_timeout_s, why)) return false;
  if (!handshake(why)) {
    transport_->disconnect();
    return false;
  }
  next_heartbeat_s_ = clock_();
  return true;
}

void BusClient::check_liveness(double now) {
  if (!health_.ok) return;  // the first death is the reason
  for (const auto& [id, v] : modules_) {
    if (v.link.kind == bus::ModuleKind::kHeld) continue;  // passive until aggregated
    const double silent = now - v.heard_s;
    if (silent > options_.module_timeout_s) {
      health_.ok = false;
      health_.code = "module_dead";
      health_.message =
          "module " + std::to_string(id) + " has not answered for " +
          std::to_string(static_cast<int>(std::round(silent * 1000))) + " ms" +
          (transport_->connected() ? "" : " (the link to " + transport_->name() + " is down)");
      return;
    }
  }
}

void BusClient::poll_until(double t_s) {
  // Each pass reads for at most 5 ms or tries one reconnection: bounded by t_s.
  for (double now = clock_(); now < t_s; now = clock_()) {
    if (!transport_->connected() || !handshaken_) {
      if (link_lost_s_ < 0) link_lost_s_ = now;
      handshaken_ = false;
      if (now >= next_reconnect_s_) {
        next_reconnect_s_ = now + options_.reconnect_period_s;
        std::string ignored;
        const double budget = std::max(0.0, t_s - now);
        if (transport_->connect(std::min(options_.connect_timeout_s, budget), &ignored) &&
            handshake(&ignored)) {
          ++stats_.reconnects;
          link_lost_s_ = -1;
          // Modules answered again: their silence while the link was down
          // is not theirs.
          for (auto& [id, v] : modules_) v.heard_s = std::max(v.heard_s, clock_());
        } else if (transport_->connected() && !handshaken_) {
          transport_->disconnect();
        }
      } else {
        // Nothing to read on a closed link: sleep to the next attempt or t_s.
        const double until = std::min(t_s, next_reconnect_s_);
        std::this_thread::sleep_for(std::chrono::duration<double>(until - now));
      }
      check_liveness(clock_());
      continue;
    }
    if (now >= next_heartbeat_s_) {
      next_heartbeat_s_ = now + options_.heartbeat_period_s;
      heartbeat_sent_s_[++heartbeat_token_] = now;
      if (heartbeat_sent_s_.size() > 64) heartbeat_sent_s_.erase(heartbeat_sent_s_.begin());
      send(bus::kBroadcastId,
           bus::Heartbeat{heartbeat_token_, static_cast<std::uint32_t>(now * 1000)});
    }
    read_for(std::min(0.005, t_s - now));
    check_liveness(clock_());
  }
}

std::vector<std::uint8_t> BusClient::arm_modules() const {
  // Walk the chain from the rig: the arm module whose parent is the host,
  // then each arm module docked to the previous one.
  std::vector<std::uint8_t> out;
  std::uint8_t parent = bus::kHostId;
  for (std::size_t guard = 0; guard <= modules_.size(); ++guard) {
    bool found = false;
    for (const auto& [id, v] : modules_) {
      if (v.link.kind == bus::ModuleKind::kArm && v.link.parent == parent) {
        out.push_back(id);
        parent = id;
        found = true;
        break;
      }
    }
    if (!found) break;
  }
  return out;
}

std::optional<std::uint8_t> BusClient::wheel_module() const {
  for (const auto& [id, v] : modules_)
    if (v.link.kind == bus::ModuleKind::kWheel) return id;
  return std::nullopt;
}

std::optional<bus::LatchResult> BusClient::take_latch_result() {
  auto r = latch_result_;
  latch_result_.reset();
  return r;
}

}  // namespace dock6d::world::hardware
