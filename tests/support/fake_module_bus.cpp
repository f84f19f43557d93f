// The scripted module bus; see fake_module_bus.hpp.
#include "tests/support/fake_module_bus.hpp"

#include <chrono>

namespace dock6d::testing {

namespace bus = world::hardware::bus;
using Clock = std::chrono::steady_clock;

FakeModuleBus::FakeModuleBus(int arm_modules) : server_(0), arm_modules_(arm_modules) {
  q_.assign(3 * arm_modules, 0.0);
  target_ = q_;
  speed_.assign(q_.size(), 0.0);
  server_.start(
      [this](asio::ip::tcp::socket& s) {
        ++connections_;
        drop_.store(false);
        session(s);
      },
      std::chrono::milliseconds(2));
}

FakeModuleBus::~FakeModuleBus() { server_.stop(); }

double FakeModuleBus::wheel_speed() const {
  std::lock_guard l(mutex_);
  return wheel_;
}

std::vector<double> FakeModuleBus::joints() const {
  std::lock_guard l(mutex_);
  return q_;
}

void FakeModuleBus::session(asio::ip::tcp::socket& s) {
  s.non_blocking(true);
  bus::FrameReader reader;
  std::uint16_t seq = 0;
  std::vector<std::uint8_t> out;
  const auto send = [&](std::uint8_t module, const bus::Message& m) {
    const auto b = bus::encode_message(module, ++seq, m);
    out.insert(out.end(), b.begin(), b.end());
  };
  const auto topology = [&] {
    bus::Topology t;
    t.links.push_back({1, bus::ModuleKind::kWheel, 0, 0, bus::kHostId, 0});
    for (int i = 0; i < arm_modules_; ++i)
      t.links.push_back({static_cast<std::uint8_t>(2 + i), bus::ModuleKind::kArm, 3, 0,
                         static_cast<std::uint8_t>(i == 0 ? bus::kHostId : 1 + i), 1});
    return t;
  };
  auto last = Clock::now();
  auto next_state = last;
  while (!server_.stopping() && !drop_.load()) {
    std::uint8_t buf[2048];
    std::error_code ec;
    const std::size_t n = s.read_some(asio::buffer(buf), ec);
    if (ec && ec != asio::error::would_block) return;  // the host went away
    if (n > 0 && !silent_.load()) {
      reader.feed(std::span(buf, n), [&](const bus::Frame& f, const bus::Message& m) {
        std::lock_guard l(mutex_);
        if (std::holds_alternative<bus::Hello>(m)) {
          send(bus::kHostId, bus::HelloReply{bus::kProtocolMajor, 0, !refuse_.load()});
        } else if (std::holds_alternative<bus::Discover>(m)) {
          send(bus::kHostId, topology());
        } else if (const auto* h = std::get_if<bus::Heartbeat>(&m)) {
          send(1, bus::HeartbeatReply{h->token, 0});
        } else if (const auto* t = std::get_if<bus::JointTargets>(&m)) {
          const int first = 3 * (f.module - 2);
          for (int j = 0; j < 3 && j < static_cast<int>(t->joints.size()); ++j) {
            if (first + j < 0 || first + j >= static_cast<int>(q_.size())) continue;
            target_[first + j] = t->joints[j].position_rad;
            speed_[first + j] = t->joints[j].speed_rad_s;
          }
        } else if (const auto* w = std::get_if<bus::WheelSpeed>(&m)) {
          wheel_ = w->speed_rad_s;
        } else if (const auto* l = std::get_if<bus::Latch>(&m)) {
          ++latch_commands_;
          latched_ = l->latch;
          send(f.module, bus::LatchResult{1, latched_, latched_ ? "" : "released"});
        }
      });
    }
    const auto now = Clock::now();
    const double dt = std::chrono::duration<double>(now - last).count();
    last = now;
    {
      std::lock_guard l(mutex_);
      for (std::size_t i = 0; i < q_.size(); ++i) {
        const double step = speed_[i] * dt;
        q_[i] += std::clamp(target_[i] - q_[i], -step, step);
      }
      if (now >= next_state && !silent_.load()) {
        next_state = now + std::chrono::milliseconds(10);
        send(1, bus::WheelState{0, wheel_});
        for (int i = 0; i < arm_modules_; ++i) {
          bus::ModuleState st;
          st.joint_rad.assign(q_.begin() + 3 * i, q_.begin() + 3 * i + 3);
          st.dock_b.latched = latched_ && i == arm_modules_ - 1;
          send(static_cast<std::uint8_t>(2 + i), st);
        }
      }
    }
    if (!out.empty()) {
      s.non_blocking(false);
      asio::write(s, asio::buffer(out), ec);
      s.non_blocking(true);
      out.clear();
      if (ec) return;
    }
    if (n == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

}  // namespace dock6d::testing
