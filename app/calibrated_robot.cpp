// The robot as calibrated; see calibrated_robot.hpp.
#include "app/calibrated_robot.hpp"

#include <fmt/format.h>

#include <stdexcept>

#include "calibration/calibration_error.hpp"

namespace dock6d::tools {

calibration::CalibrationFile load_robot_calibration(const std::string& path,
                                                    const world::Robot& robot) {
  calibration::CalibrationFile c = calibration::read_calibration_file(path, &robot.chain());
  const world::CameraIntrinsics k = robot.camera_intrinsics();
  if (c.intrinsics.width_px != k.width_px || c.intrinsics.height_px != k.height_px)
    throw calibration::DataError(
        fmt::format("{}:1:1: intrinsics are for {}x{} images, expected the robot camera's {}x{}",
                    path, c.intrinsics.width_px, c.intrinsics.height_px, k.width_px, k.height_px));
  return c;
}

CalibratedRobot::CalibratedRobot(world::Robot& inner, calibration::CalibrationFile calibration)
    : ForwardingRobot(inner), calibration_(std::move(calibration)) {
  if (calibration_.kind == "chain" && calibration_.joint_offsets_rad.size() != inner_.chain().dof())
    throw std::invalid_argument(
        fmt::format("CalibratedRobot: the calibration has {} joint offsets, the chain {} joints",
                    calibration_.joint_offsets_rad.size(), inner_.chain().dof()));
}

const world::model::Chain& CalibratedRobot::chain() const {
  const world::model::Chain& inner = inner_.chain();
  if (chain_modules_ == inner.modules.size() && chain_modules_ > 0) return chain_;
  chain_ = inner;
  chain_modules_ = inner.modules.size();
  if (calibration_.ee_T_camera) chain_.camera_in_end_dock = *calibration_.ee_T_camera;
  // Connections the file has; a module aggregated since keeps the inner one.
  const std::size_t n = std::min(calibration_.connections.size(), chain_.connections.size());
  for (std::size_t m = 1; m < n; ++m) chain_.connections[m] = calibration_.connections[m];
  return chain_;
}

Eigen::VectorXd CalibratedRobot::joint_offsets_rad() const {
  Eigen::VectorXd o = Eigen::VectorXd::Zero(inner_.chain().dof());
  const Eigen::Index n = std::min(o.size(), calibration_.joint_offsets_rad.size());
  o.head(n) = calibration_.joint_offsets_rad.head(n);
  return o;
}

Eigen::VectorXd CalibratedRobot::joint_positions() const {
  Eigen::VectorXd q = inner_.joint_positions();
  const Eigen::VectorXd o = joint_offsets_rad();
  if (q.size() == o.size()) q += o;
  return q;
}

Eigen::VectorXd CalibratedRobot::to_encoder(const Eigen::VectorXd& target_rad) const {
  // A target of the wrong size goes through unchanged, for the inner robot
  // to refuse with its own message.
  const Eigen::VectorXd o = joint_offsets_rad();
  return target_rad.size() == o.size() ? Eigen::VectorXd(target_rad - o) : target_rad;
}

void CalibratedRobot::forward_joints(const world::JointCommand& command) {
  world::JointCommand c = command;
  c.target_rad = to_encoder(command.target_rad);
  c.send_to(inner_);
}

}  // namespace dock6d::tools
