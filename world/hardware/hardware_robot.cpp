// The hardware Robot; see hardware_robot.hpp.
#include "world/hardware/hardware_robot.hpp"

#include <algorithm>

#include "world/model/chain.hpp"

namespace dock6d::world::hardware {

HardwareRobot::HardwareRobot(const HardwareSpec& spec, std::unique_ptr<BusClient> bus)
    : bus_(std::move(bus)), spec_(spec), chain_(spec.chain) {}

HardwareRobot::~HardwareRobot() {
  if (camera_) camera_->stop();
}

std::unique_ptr<HardwareRobot> HardwareRobot::connect(const HardwareSpec& spec,
                                                      const BusAddress& bus_address,
                                                      const std::string& camera_source,
                                                      std::string* why,
                                                      const std::optional<BusAddress>& servo_bus) {
  // The clock starts before the bus does; the robot reads it through this
  // shared start point so bus time stamps and now() agree.
  auto start =
      std::make_shared<std::chrono::steady_clock::time_point>(std::chrono::steady_clock::now());
  auto clock = [start] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - *start).count();
  };
  auto client = std::make_unique<BusClient>(make_transport(bus_address), spec.bus, clock);
  if (!client->start(why)) {
    if (why) *why = "module_dead: " + *why;
    return nullptr;
  }
  std::unique_ptr<HardwareRobot> robot(new HardwareRobot(spec, std::move(client)));
  robot->start_ = *start;
  if (!camera_source.empty()) {
    robot->camera_ = std::make_unique<CameraStream>(camera_source, clock);
    if (!robot->camera_->start(spec.camera_timeout_s, why)) return nullptr;
  }
  const int bus_dof = [&] {
    int n = 0;
    for (auto id : robot->bus_->arm_modules()) n += robot->bus_->modules().at(id).link.joints;
    return n;
  }();
  if (bus_dof != robot->chain_.dof()) {
    if (why)
      *why = "the bus has " + std::to_string(bus_dof) + " arm joints, the hardware file's chain " +
             std::to_string(robot->chain_.dof());
    return nullptr;
  }
  if (!spec.servos.empty()) {
    if (!servo_bus) {
      if (why) *why = "the hardware file maps the joints to servos: a servo bus is needed";
      return nullptr;
    }
    robot->servos_ = std::make_unique<DynamixelJoints>(make_transport(*servo_bus), spec.servos);
    if (!robot->servos_->start(spec.bus.connect_timeout_s, why)) {
      if (why) *why = "module_dead: " + *why;
      return nullptr;
    }
  }
  robot->tick_s_ = robot->now();
  return robot;
}

double HardwareRobot::now() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void HardwareRobot::wait(double dt_s) {
  ++timing_.waits;
  const double t = now();
  double tick = tick_s_ + std::max(0.0, dt_s);
  if (tick < t) {
    // Late: the work since the last tick took longer than dt. Count it and
    // restart the rate from now rather than rushing to catch up.
    ++timing_.overruns;
    timing_.last_overrun_s = t - tick;
    timing_.max_overrun_s = std::max(timing_.max_overrun_s, timing_.last_overrun_s);
    tick = t;
  }
  if (servos_) servos_->read();  // one sync read a tick, bounded by its timeout
  bus_->poll_until(tick);
  tick_s_ = tick;
}

Eigen::VectorXd HardwareRobot::joint_positions() const {
  if (servos_ && servos_->positions().size() == chain_.dof()) return servos_->positions();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(chain_.dof());
  int at = 0;
  for (const std::uint8_t id : bus_->arm_modules()) {
    const ModuleView& v = bus_->modules().at(id);
    for (int j = 0; j < v.link.joints && at < q.size(); ++j, ++at)
      if (v.state && j < static_cast<int>(v.state->joint_rad.size())) q[at] = v.state->joint_rad[j];
  }
  return q;
}

void HardwareRobot::command_joints(const Eigen::VectorXd& target_rad, double max_speed_rad_s) {
  command_joints_at(target_rad, Eigen::VectorXd::Constant(target_rad.size(), max_speed_rad_s));
}

void HardwareRobot::command_joints_at(const Eigen::VectorXd& target_rad,
                                      const Eigen::VectorXd& max_speed_rad_s) {
  if (target_rad.size() != chain_.dof() || max_speed_rad_s.size() != chain_.dof())
    throw std::invalid_argument("command_joints: " + std::to_string(target_rad.size()) +
                                " targets and " + std::to_string(max_speed_rad_s.size()) +
                                " speeds for " + std::to_string(chain_.dof()) + " joints");
  if (servos_) {
    Eigen::VectorXd speed(chain_.dof());
    int k = 0;
    for (const auto& m : chain_.modules)
      for (const auto& j : m.joints) {
        speed[k] = std::clamp(max_speed_rad_s[k], 0.0, j.max_speed_rad_s);
        ++k;
      }
    servos_->command(target_rad, speed);
    return;
  }
  int at = 0;
  std::size_t module = 0;
  for (const std::uint8_t id : bus_->arm_modules()) {
    const ModuleView& v = bus_->modules().at(id);
    bus::JointTargets t;
    for (int j = 0; j < v.link.joints && at < target_rad.size(); ++j, ++at) {
      double limit = 1e9;
      if (module < chain_.modules.size() && j < chain_.modules[module].dof())
        limit = chain_.modules[module].joints[j].max_speed_rad_s;
      t.joints.push_back({target_rad[at], std::clamp(max_speed_rad_s[at], 0.0, limit)});
    }
    bus_->send(id, t);
    ++module;
  }
}

double HardwareRobot::wheel_speed() const {
  const auto id = bus_->wheel_module();
  if (!id) return 0;
  const ModuleView& v = bus_->modules().at(*id);
  return v.wheel ? v.wheel->speed_rad_s : 0.0;
}

void HardwareRobot::command_wheel_speed(double rad_s) {
  const auto id = bus_->wheel_module();
  if (!id) return;
  const double max = spec_.rig.wheel_max_speed_rad_s > 0 ? spec_.rig.wheel_max_speed_rad_s : 1e6;
  bus_->send(*id, bus::WheelSpeed{std::clamp(rad_s, 0.0, max)});
}

std::optional<CameraFrame> HardwareRobot::camera_frame() {
  if (!camera_) return std::nullopt;
  return camera_->take_frame();
}

void HardwareRobot::command_latch(bool latch) {
  const auto arm = bus_->arm_modules();
  if (arm.empty()) return;
  latch_message_.clear();
  bus_->send(arm.back(), bus::Latch{1, latch});
}

DockStatus HardwareRobot::dock_status() const {
  DockStatus s;
  const auto arm = bus_->arm_modules();
  if (!arm.empty()) {
    const ModuleView& v = bus_->modules().at(arm.back());
    if (v.state) {
      s.latched = v.state->dock_b.latched;
      s.contact = v.state->dock_b.contact;
    }
  }
  // The latch outcome arrives in its own message; keep its reason.
  if (auto r = bus_->take_latch_result()) latch_message_ = r->latched ? "" : r->reason;
  s.message = latch_message_;
  return s;
}

bool HardwareRobot::aggregate_latched_module(std::string* why_not) {
  const auto arm = bus_->arm_modules();
  if (arm.empty()) {
    if (why_not) *why_not = "the bus has no arm";
    return false;
  }
  std::optional<std::uint8_t> held;
  for (const auto& [id, v] : bus_->modules())
    if (v.link.kind == bus::ModuleKind::kHeld && v.link.parent == arm.back()) held = id;
  if (!held || !dock_status().latched) {
    if (why_not) *why_not = "nothing is latched to the end dock";
    return false;
  }
  const std::uint8_t mated_dock = bus_->modules().at(*held).link.dock;
  bus_->send(arm.back(), bus::Aggregate{1});
  // The bus answers with a topology in which the held module is part of the arm.
  const double deadline = now() + spec_.bus.handshake_timeout_s;
  while (now() < deadline && bus_->arm_modules().size() == arm.size())
    bus_->poll_until(std::min(deadline, now() + 0.01));
  if (bus_->arm_modules().size() == arm.size()) {
    if (why_not) *why_not = "the bus did not report the aggregated module";
    return false;
  }
  const model::ModuleSpec& spec = spec_.chain.modules.front();
  chain_.camera_module = chain_.camera_module_index();
  chain_.append(mated_dock == 1 ? model::reversed(spec) : spec, model::mated_connection(0));
  tick_s_ = now();
  return true;
}

}  // namespace dock6d::world::hardware
