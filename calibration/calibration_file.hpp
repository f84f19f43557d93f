// calibration.yaml, what `dock6d calibrate` writes (format:
// calibration/README.md, a contract). Written atomically (temp file +
// rename): a failed run leaves no half-written file.
#pragma once

#include <optional>
#include <string>

#include "calibration/chain_calibration.hpp"
#include "calibration/hand_eye.hpp"
#include "calibration/intrinsics_calibration.hpp"
#include "world/model/chain.hpp"

namespace dock6d::calibration {

// The text of calibration.yaml for each kind of solve.
std::string calibration_yaml(const IntrinsicsResult& r);
std::string calibration_yaml(const HandEyeResult& r);
std::string calibration_yaml(const ChainCalibrationResult& r, const world::model::Chain& chain);

// What a calibration file gives back to a user of the robot.
struct CalibrationFile {
  std::string kind;  // intrinsics | hand-eye | chain
  world::CameraIntrinsics intrinsics;
  std::optional<Pose> ee_T_camera, base_T_board;
  double rms_px = 0;
  // chain only:
  std::string chain_name;
  int chain_dof = 0;
  Eigen::VectorXd joint_offsets_rad;
  std::vector<Pose> connections;  // [0] unused (identity)
};

// Reads calibration.yaml. With `chain`, a chain calibration must have been
// made for it (same name, joints and modules) else DataError ("written for
// chain X with N joints, expected ..."). Throws DataError on any problem.
CalibrationFile read_calibration_file(const std::string& path,
                                      const world::model::Chain* chain = nullptr);

}  // namespace dock6d::calibration
