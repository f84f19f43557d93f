// Eye-in-hand calibration on synthetic scenes with known truth: recovery
// from exact and from noisy robot poses, the pose-error model against
// trusting the poses, and the degenerate cases that must fail clearly.
#include "calibration/hand_eye.hpp"

#include <gtest/gtest.h>

#include <random>

#include "calibration/calibration_error.hpp"
#include "calibration/camera_model.hpp"
#include "calibration/synthetic_dataset.hpp"

namespace dock6d::calibration {
namespace {

constexpr double kDeg = M_PI / 180;

BoardObservations projected(const HandEyeScene& s, double sigma_px, std::mt19937_64& rng) {
  BoardObservations obs;
  for (int i = 0; i < static_cast<int>(s.base_T_ee.size()); ++i) {
    BoardView v = project_board(s.board, s.camera, s.camera_T_board(i), i);
    add_corner_noise(v, sigma_px, rng);
    obs.views.push_back(v);
  }
  return obs;
}

TEST(HandEye, RecoversTheMountFromExactPoses) {
  const HandEyeScene s = make_hand_eye_scene(3, 25);
  std::mt19937_64 rng(3);
  const HandEyeResult r = calibrate_hand_eye(projected(s, 0.3, rng), s.base_T_ee, s.camera);
  ASSERT_TRUE(r.summary.usable) << r.summary.message;
  EXPECT_LT(rotation_error_rad(r.ee_T_camera, s.ee_T_camera) / kDeg, 0.04);
  EXPECT_LT(translation_error_m(r.ee_T_camera, s.ee_T_camera), 0.25e-3);
  EXPECT_LT(rotation_error_rad(r.base_T_board, s.base_T_board) / kDeg, 0.05);
  EXPECT_LT(translation_error_m(r.base_T_board, s.base_T_board), 0.3e-3);
  // Converged on the noise: RMS near 0.3 px * sqrt(2) per corner.
  EXPECT_NEAR(r.summary.rms_px, 0.3 * std::sqrt(2.0), 0.08);
  EXPECT_GT(r.summary.iterations, 0);
  // Sigmas come from the covariance, and the intrinsics are reported held.
  const ParameterEstimate* rx = r.summary.find("ee_T_camera.rx");
  ASSERT_NE(rx, nullptr);
  EXPECT_GT(rx->sigma, 0);
  EXPECT_LT(rx->sigma, 0.05 * kDeg);
  ASSERT_NE(r.summary.find("fx"), nullptr);
  EXPECT_TRUE(r.summary.find("fx")->held);
}

TEST(HandEye, ModellingPoseErrorBeatsTrustingThePoses) {
  // Over a few scenes with 0.5 mm / 0.05 deg pose error: the model's
  // translation error is smaller than the reprojection-only refinement's.
  double modelled = 0, trusted = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const HandEyeScene s = make_hand_eye_scene(seed, 25);
    std::mt19937_64 rng(seed + 100);
    const BoardObservations obs = projected(s, 0.3, rng);
    std::vector<Pose> noisy;
    for (const auto& e : s.base_T_ee) noisy.push_back(perturb_pose(e, 0.05 * kDeg, 0.5e-3, rng));
    HandEyeOptions o;
    const HandEyeResult a = calibrate_hand_eye(obs, noisy, s.camera, o);
    o.model_robot_pose_error = false;
    const HandEyeResult b = calibrate_hand_eye(obs, noisy, s.camera, o);
    modelled += translation_error_m(a.ee_T_camera, s.ee_T_camera);
    trusted += translation_error_m(b.ee_T_camera, s.ee_T_camera);
    EXPECT_LT(translation_error_m(a.ee_T_camera, s.ee_T_camera), 0.8e-3) << "seed " << seed;
    EXPECT_LT(rotation_error_rad(a.ee_T_camera, s.ee_T_camera) / kDeg, 0.1) << "seed " << seed;
  }
  EXPECT_LT(modelled, trusted);
}

// Why calibrate_hand_eye refused the scene ("" when it did not).
std::string refusal(const HandEyeScene& s, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  try {
    calibrate_hand_eye(projected(s, 0.3, rng), s.base_T_ee, s.camera);
  } catch (const DegenerateDataError& e) {
    return e.what();
  }
  return "";
}

TEST(HandEye, TooFewPosesFailWithTheReason) {
  const HandEyeScene s = make_hand_eye_scene(5, 4);
  const std::string why = refusal(s, 5);
  EXPECT_NE(why.find("too few poses"), std::string::npos) << "4 poses: '" << why << "'";
}

TEST(HandEye, RotationAboutOneAxisFailsWithTheReason) {
  // The end effector only turns about the optical axis: the mount's
  // translation along that axis is undetermined.
  HandEyeScene s = make_hand_eye_scene(6, 1);
  const Pose first = s.base_T_ee[0];
  s.base_T_ee.clear();
  for (int i = 0; i < 10; ++i) {
    Pose turn = Pose::Identity();
    turn.linear() =
        Eigen::AngleAxisd((i - 5) * 2 * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    s.base_T_ee.push_back(first * s.ee_T_camera * turn * s.ee_T_camera.inverse());
  }
  const std::string why = refusal(s, 6);
  EXPECT_NE(why.find("too little rotation"), std::string::npos)
      << "rotation about one axis: '" << why << "'";
}

}  // namespace
}  // namespace dock6d::calibration
