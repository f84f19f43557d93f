// The Dynamixel chain; see dynamixel_joints.hpp.
#include "world/hardware/dynamixel_joints.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace dock6d::world::hardware {
namespace {

double seconds_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

constexpr double kRadPerPulse = 2 * M_PI / dxl::xseries::kPulsesPerTurn;
constexpr double kRadSPerVelocityUnit = dxl::xseries::kRpmPerVelocityUnit * 2 * M_PI / 60;

}  // namespace

std::int32_t servo_pulses(double joint_rad, const ServoMapping& m) {
  const double servo_rad = m.direction * joint_rad * m.gear_ratio + m.zero_rad;
  return static_cast<std::int32_t>(std::lround(servo_rad / kRadPerPulse)) +
         static_cast<std::int32_t>(dxl::xseries::kCentrePosition);
}

double joint_angle(std::int32_t pulses, const ServoMapping& m) {
  const double servo_rad =
      (pulses - static_cast<std::int32_t>(dxl::xseries::kCentrePosition)) * kRadPerPulse;
  return (servo_rad - m.zero_rad) / (m.direction * m.gear_ratio);
}

std::uint32_t profile_velocity(double joint_speed_rad_s, const ServoMapping& m) {
  const double units = std::abs(joint_speed_rad_s) * m.gear_ratio / kRadSPerVelocityUnit;
  return static_cast<std::uint32_t>(std::clamp(std::lround(units), 1L, 32767L));
}

DynamixelJoints::DynamixelJoints(std::unique_ptr<Transport> transport,
                                 std::vector<ServoMapping> servos, double reply_timeout_s)
    : transport_(std::move(transport)),
      servos_(std::move(servos)),
      reply_timeout_s_(reply_timeout_s),
      positions_(Eigen::VectorXd::Zero(static_cast<int>(servos_.size()))),
      moving_(servos_.size(), false) {}

std::vector<dxl::Packet> DynamixelJoints::exchange(const dxl::Packet& p, std::size_t replies,
                                                   double timeout_s) {
  std::vector<dxl::Packet> got;
  if (!transport_->connected() || !transport_->write_all(dxl::encode_packet(p), timeout_s))
    return got;
  const double deadline = seconds_now() + timeout_s;
  std::uint8_t buf[2048];
  while (got.size() < replies && seconds_now() < deadline && transport_->connected()) {
    const std::size_t n = transport_->read_some(buf, std::max(0.0, deadline - seconds_now()));
    reader_.feed(std::span(buf, n), [&](const dxl::Packet& r) {
      if (r.instruction == dxl::Instruction::kStatus) got.push_back(r);
    });
  }
  return got;
}

bool DynamixelJoints::start(double timeout_s, std::string* why) {
  if (!transport_->connect(timeout_s, why)) return false;
  for (const ServoMapping& s : servos_) {
    const auto id = static_cast<std::uint8_t>(s.id);
    if (exchange(dxl::ping(id), 1, timeout_s).empty()) {
      if (why) *why = "servo " + std::to_string(s.id) + " does not answer a ping";
      return false;
    }
    const std::uint8_t on = 1;
    exchange(dxl::write(id, dxl::xseries::kTorqueEnable, std::span(&on, 1)), 1, timeout_s);
  }
  return read();
}

void DynamixelJoints::command(const Eigen::VectorXd& target_rad,
                              const Eigen::VectorXd& speed_rad_s) {
  std::vector<dxl::SyncWriteItem> items;
  for (std::size_t i = 0; i < servos_.size() && static_cast<int>(i) < target_rad.size(); ++i) {
    std::vector<std::uint8_t> data = dxl::le_bytes(profile_velocity(speed_rad_s[i], servos_[i]), 4);
    const auto goal =
        dxl::le_bytes(static_cast<std::uint32_t>(servo_pulses(target_rad[i], servos_[i])), 4);
    data.insert(data.end(), goal.begin(), goal.end());
    items.push_back({static_cast<std::uint8_t>(servos_[i].id), std::move(data)});
  }
  if (transport_->connected())  // Sync Write has no status reply
    transport_->write_all(dxl::encode_packet(dxl::sync_write(dxl::xseries::kCommandAddress,
                                                             dxl::xseries::kCommandLength, items)),
                          reply_timeout_s_);
}

bool DynamixelJoints::read() {
  if (!transport_->connected()) {
    std::string ignored;
    if (!transport_->connect(reply_timeout_s_, &ignored)) return false;
    reader_.reset();
  }
  std::vector<std::uint8_t> ids;
  for (const auto& s : servos_) ids.push_back(static_cast<std::uint8_t>(s.id));
  ++stats_.sync_reads;
  const auto replies =
      exchange(dxl::sync_read(dxl::xseries::kFeedbackAddress, dxl::xseries::kFeedbackLength, ids),
               ids.size(), reply_timeout_s_);
  std::size_t answered = 0;
  for (const dxl::Packet& r : replies) {
    if (r.error != 0) ++stats_.servo_errors;
    if (r.params.size() != dxl::xseries::kFeedbackLength) continue;
    for (std::size_t i = 0; i < servos_.size(); ++i) {
      if (servos_[i].id != r.id) continue;
      moving_[i] = r.params[0] != 0;
      const std::size_t at = dxl::xseries::kPresentPosition - dxl::xseries::kFeedbackAddress;
      const auto pulses =
          static_cast<std::int32_t>(dxl::le_value(std::span(r.params).subspan(at, 4)));
      positions_[static_cast<int>(i)] = joint_angle(pulses, servos_[i]);
      ++answered;
    }
  }
  stats_.missing_replies += ids.size() - std::min(ids.size(), answered);
  return answered == ids.size();
}

}  // namespace dock6d::world::hardware
