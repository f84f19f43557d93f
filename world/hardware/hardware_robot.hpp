// The Robot interface on real modules: the joints, the wheel and the dock
// over the module bus (bus_client.hpp, PROTOCOL.md), the camera through
// cv::VideoCapture (camera_stream.hpp), the chain and data sheets from the
// hardware file (hardware_file.hpp). Time is the wall clock: `now()` counts
// from construction and `wait(dt)` reads the bus until the next tick, so a
// loop of waits keeps its rate; a wait that starts late is an overrun
// (counted, the loop catches up rather than drifting).
//
// A module that stops answering does not hang anything: commands are
// dropped while the link is down, the client reconnects, and `health()`
// turns to `module_dead` once a module was silent for the file's
// module_timeout_s. The run loop (app/) stops the mission on it.
#pragma once

#include <chrono>
#include <memory>
#include <string>

#include "world/hardware/bus_client.hpp"
#include "world/hardware/camera_stream.hpp"
#include "world/hardware/dynamixel_joints.hpp"
#include "world/hardware/hardware_file.hpp"
#include "world/robot.hpp"

namespace dock6d::world::hardware {

struct TimingStats {
  std::uint64_t waits = 0;
  std::uint64_t overruns = 0;  // waits that began after their tick had passed
  double max_overrun_s = 0;
  double last_overrun_s = 0;
};

class HardwareRobot final : public Robot {
 public:
  // Connects the bus and the camera (empty camera: none, no frames); null
  // with why when either fails within the file's timeouts.
  // With servos in the hardware file the joints move and read on the
  // Dynamixel bus at `servo_bus` (the module bus keeps the wheel, the dock
  // and the topology).
  static std::unique_ptr<HardwareRobot> connect(
      const HardwareSpec& spec, const BusAddress& bus_address, const std::string& camera_source,
      std::string* why, const std::optional<BusAddress>& servo_bus = std::nullopt);
  ~HardwareRobot() override;

  double now() const override;
  void wait(double dt_s) override;
  Eigen::VectorXd joint_positions() const override;
  void command_joints(const Eigen::VectorXd& target_rad, double max_speed_rad_s) override;
  void command_joints_at(const Eigen::VectorXd& target_rad,
                         const Eigen::VectorXd& max_speed_rad_s) override;
  double wheel_speed() const override;
  void command_wheel_speed(double rad_s) override;
  std::optional<CameraFrame> camera_frame() override;
  CameraIntrinsics camera_intrinsics() const override { return spec_.camera; }
  void command_latch(bool latch) override;
  DockStatus dock_status() const override;
  const model::Chain& chain() const override { return chain_; }
  bool aggregate_latched_module(std::string* why_not) override;
  RigInfo rig() const override { return spec_.rig; }

  // Overrides the nominal intrinsics (a calibration file).
  void set_camera_intrinsics(const CameraIntrinsics& c) { spec_.camera = c; }
  BusHealth health() const { return bus_->health(); }
  const TimingStats& timing() const { return timing_; }
  const BusClient& bus() const { return *bus_; }
  const DynamixelJoints* servos() const { return servos_.get(); }

 private:
  HardwareRobot(const HardwareSpec& spec, std::unique_ptr<BusClient> bus);
  std::unique_ptr<BusClient> bus_;
  std::unique_ptr<CameraStream> camera_;
  std::unique_ptr<DynamixelJoints> servos_;
  HardwareSpec spec_;
  model::Chain chain_;
  std::chrono::steady_clock::time_point start_;
  double tick_s_ = 0;                  // where the last wait's tick fell
  mutable std::string latch_message_;  // the last failed latch's reason, kept until the next
  TimingStats timing_;
};

}  // namespace dock6d::world::hardware
