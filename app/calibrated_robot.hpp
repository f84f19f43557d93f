// The robot as a calibration file describes it (`dock6d run|batch
// --calibration FILE`): a Robot that wraps the world's (sim or hardware) and
// gives the skills the calibrated camera and chain instead of the nominal
// ones. FILE is the calibration.yaml of `dock6d calibrate` (format:
// calibration/README.md).
//
//   CalibratedRobot robot(inner, load_robot_calibration(path, inner));
//   context.bind(robot, target);
//
// What changes for the skills, by the file's kind:
//   - intrinsics, hand-eye, chain: camera_intrinsics() is the file's (with
//     its distortion, which the tag detector undistorts with);
//   - hand-eye, chain: chain().camera_in_end_dock is the file's ee_T_camera;
//   - chain: chain().connections are the file's, and the joint zero offsets
//     are applied both ways: joint_positions() = encoder + offset (the file's
//     q_true = q_reported + offset), a commanded angle q goes to the encoder
//     as q - offset.
// A module aggregated during the run has no calibrated connection: the
// chain grows with the inner robot's (nominal) connection for it, its joints
// get no offset.
#pragma once

#include <Eigen/Core>
#include <string>

#include "calibration/calibration_file.hpp"
#include "world/forwarding_robot.hpp"

namespace dock6d::tools {

// Reads FILE for this robot. Throws calibration::DataError
// (`file:line:column: ...`) when it is malformed, when a chain calibration
// was made for another chain (name, joints, modules), or when its
// intrinsics are for another image size than the robot's camera.
calibration::CalibrationFile load_robot_calibration(const std::string& path,
                                                    const world::Robot& robot);

class CalibratedRobot final : public world::ForwardingRobot {
 public:
  // `inner` must outlive this. Throws std::invalid_argument when a chain
  // calibration's joint count is not the inner chain's.
  CalibratedRobot(world::Robot& inner, calibration::CalibrationFile calibration);

  // The calls the calibration changes; the others go to `inner` unchanged.
  Eigen::VectorXd joint_positions() const override;
  world::CameraIntrinsics camera_intrinsics() const override { return calibration_.intrinsics; }
  const world::model::Chain& chain() const override;

  // The zero offsets applied now (q_true = q_reported + offset), one per
  // joint of the current chain (0 for joints the file does not cover).
  Eigen::VectorXd joint_offsets_rad() const;
  const calibration::CalibrationFile& calibration() const { return calibration_; }

 private:
  // A commanded angle q goes to the encoder as q - offset.
  void forward_joints(const world::JointCommand& command) override;
  Eigen::VectorXd to_encoder(const Eigen::VectorXd& target_rad) const;
  calibration::CalibrationFile calibration_;
  // The calibrated chain, rebuilt from the inner one when that grows.
  mutable world::model::Chain chain_;
  mutable std::size_t chain_modules_ = 0;
};

}  // namespace dock6d::tools
