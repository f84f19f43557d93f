// The emulated Dynamixel chain; see emulated_dynamixel.hpp.
#include "app/emulator/emulated_dynamixel.hpp"

#include <cmath>
#include <optional>

#include "world/hardware/dynamixel_joints.hpp"

namespace dock6d::tools::emulator {

namespace dxl = world::hardware::dxl;
using world::hardware::ServoMapping;

namespace {
constexpr std::uint16_t kModelXm430W350 = 1020;
constexpr double kRadSPerVelocityUnit = dxl::xseries::kRpmPerVelocityUnit * 2 * M_PI / 60;

// Whether a request parsed, and is for the control-table block at `address`
// of `length` bytes (the one block each instruction serves here).
template <class Request>
bool asks_for(const std::optional<Request>& r, std::uint16_t address, std::uint16_t length) {
  return r && r->address == address && r->length == length;
}
}  // namespace

EmulatedDynamixel::EmulatedDynamixel(world::Robot& robot, std::uint16_t port)
    : robot_(robot), acceptor_(io_, {asio::ip::make_address("127.0.0.1"), port}) {
  port_ = acceptor_.local_endpoint().port();
  acceptor_.non_blocking(true);
  goal_rad_ = robot_.joint_positions();
}

void EmulatedDynamixel::reply(const dxl::Packet& p) {
  const auto b = dxl::encode_packet(p);
  out_.insert(out_.end(), b.begin(), b.end());
}

std::vector<std::uint8_t> EmulatedDynamixel::feedback(int joint) const {
  const Eigen::VectorXd q = robot_.joint_positions();
  const double left = std::abs(goal_rad_[joint] - q[joint]);
  std::vector<std::uint8_t> f(dxl::xseries::kFeedbackLength, 0);
  f[0] = left > 0.005 ? 1 : 0;  // Moving
  const auto pos = dxl::le_bytes(
      static_cast<std::uint32_t>(world::hardware::servo_pulses(q[joint], ServoMapping{})), 4);
  std::copy(pos.begin(), pos.end(), f.begin() + 10);  // 132 - 122
  return f;
}

void EmulatedDynamixel::handle(const dxl::Packet& p) {
  ++packets_in_;
  const int dof = robot_.chain().dof();
  const auto joint_of = [&](int id) { return id >= 1 && id <= dof ? id - 1 : -1; };
  switch (p.instruction) {
    case dxl::Instruction::kPing:
      if (joint_of(p.id) >= 0)
        reply(dxl::status(p.id, 0, {kModelXm430W350 & 0xFF, kModelXm430W350 >> 8, 0x2D}));
      break;
    case dxl::Instruction::kWrite:
      if (joint_of(p.id) >= 0) reply(dxl::status(p.id, 0, {}));
      break;
    case dxl::Instruction::kRead:
      if (joint_of(p.id) >= 0 && asks_for(dxl::parse_read(p), dxl::xseries::kPresentPosition, 4)) {
        const auto f = feedback(joint_of(p.id));
        reply(dxl::status(p.id, 0, {f.begin() + 10, f.end()}));
      }
      break;
    case dxl::Instruction::kSyncWrite: {
      const auto w = dxl::parse_sync_write(p);
      if (!asks_for(w, dxl::xseries::kCommandAddress, dxl::xseries::kCommandLength)) break;
      if (goal_rad_.size() != dof) goal_rad_ = robot_.joint_positions();
      Eigen::VectorXd speed = Eigen::VectorXd::Zero(dof);
      for (const auto& item : w->items) {
        const int j = joint_of(item.id);
        if (j < 0) continue;
        speed[j] = dxl::le_value(std::span(item.data).first(4)) * kRadSPerVelocityUnit;
        goal_rad_[j] = world::hardware::joint_angle(
            static_cast<std::int32_t>(dxl::le_value(std::span(item.data).subspan(4, 4))),
            ServoMapping{});
      }
      robot_.command_joints_at(goal_rad_, speed);
      break;
    }
    case dxl::Instruction::kSyncRead: {
      const auto r = dxl::parse_sync_read(p);
      if (!asks_for(r, dxl::xseries::kFeedbackAddress, dxl::xseries::kFeedbackLength)) break;
      for (const std::uint8_t id : r->ids)
        if (joint_of(id) >= 0) reply(dxl::status(id, 0, feedback(joint_of(id))));
      break;
    }
    default:
      break;
  }
}

void EmulatedDynamixel::poll() {
  {
    auto s = std::make_unique<asio::ip::tcp::socket>(io_);
    std::error_code ec;
    acceptor_.accept(*s, ec);
    if (!ec) {
      s->non_blocking(true);
      s->set_option(asio::ip::tcp::no_delay(true), ec);
      client_ = std::move(s);
      reader_.reset();
      out_.clear();
    }
  }
  if (!client_) return;
  for (int guard = 0; guard < 64; ++guard) {
    std::uint8_t buf[4096];
    std::error_code ec;
    const std::size_t n = client_->read_some(asio::buffer(buf), ec);
    if (ec == asio::error::would_block) break;
    if (ec) {
      client_.reset();
      return;
    }
    reader_.feed(std::span(buf, n), [&](const dxl::Packet& p) { handle(p); });
  }
  if (!out_.empty()) {
    std::error_code ec;
    const std::size_t n = client_->write_some(asio::buffer(out_), ec);
    if (ec && ec != asio::error::would_block) {
      client_.reset();
      return;
    }
    out_.erase(out_.begin(), out_.begin() + static_cast<std::ptrdiff_t>(n));
  }
}

}  // namespace dock6d::tools::emulator
