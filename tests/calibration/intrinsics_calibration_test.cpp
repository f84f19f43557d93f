// Intrinsics from board views: recovery on exact corners + 0.3 px noise,
// agreement with cv::calibrateCamera on the same corners, and the
// degenerate cases.
#include "calibration/intrinsics_calibration.hpp"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <random>

#include "calibration/calibration_error.hpp"
#include "calibration/synthetic_dataset.hpp"
#include "tests/support/opencv_intrinsics.hpp"

namespace dock6d::calibration {
namespace {

BoardObservations views(const HandEyeScene& s, const world::CameraIntrinsics& truth,
                        std::mt19937_64& rng) {
  BoardObservations obs;
  for (int i = 0; i < static_cast<int>(s.base_T_ee.size()); ++i) {
    BoardView v = project_board(s.board, truth, s.camera_T_board(i), i);
    add_corner_noise(v, 0.3, rng);
    obs.views.push_back(v);
  }
  return obs;
}

TEST(IntrinsicsCalibration, RecoversTheCameraAndAgreesWithOpenCv) {
  const HandEyeScene s = make_hand_eye_scene(21, 20);
  world::CameraIntrinsics truth = s.camera;
  truth.fx *= 1.015;
  truth.fy *= 1.01;
  truth.cx -= 7;
  truth.cy += 4;
  truth.distortion = {-0.11, 0.02, 0.0005, -0.0003, 0};
  std::mt19937_64 rng(21);
  const BoardObservations obs = views(s, truth, rng);
  const IntrinsicsResult r = calibrate_intrinsics(obs, s.camera);
  ASSERT_TRUE(r.summary.usable) << r.summary.message;
  EXPECT_NEAR(r.intrinsics.fx, truth.fx, 0.003 * truth.fx);
  EXPECT_NEAR(r.intrinsics.fy, truth.fy, 0.003 * truth.fy);
  EXPECT_NEAR(r.intrinsics.cx, truth.cx, 1.0);
  EXPECT_NEAR(r.intrinsics.cy, truth.cy, 1.0);
  EXPECT_NEAR(r.intrinsics.distortion[0], truth.distortion[0], 0.01);
  EXPECT_NEAR(r.intrinsics.distortion[2], truth.distortion[2], 0.0005);
  EXPECT_NEAR(r.summary.rms_px, 0.3 * std::sqrt(2.0), 0.08);
  EXPECT_TRUE(r.summary.find("k3")->held);
  EXPECT_GT(r.summary.find("fx")->sigma, 0);
  EXPECT_LT(r.summary.find("fx")->sigma, 2.0);

  const testing::OpenCvIntrinsics peer = testing::opencv_intrinsics(obs, s.camera);
  EXPECT_NEAR(r.intrinsics.fx, peer.k.at<double>(0, 0), 0.1);
  EXPECT_NEAR(r.intrinsics.fy, peer.k.at<double>(1, 1), 0.1);
  EXPECT_NEAR(r.intrinsics.cx, peer.k.at<double>(0, 2), 0.1);
  EXPECT_NEAR(r.intrinsics.cy, peer.k.at<double>(1, 2), 0.1);
  EXPECT_NEAR(r.intrinsics.distortion[0], peer.dist.at<double>(0), 1e-3);
  EXPECT_NEAR(r.summary.rms_px, peer.rms_px, 0.01);
}

TEST(IntrinsicsCalibration, TooFewViewsOrOneOrientationFail) {
  const HandEyeScene s = make_hand_eye_scene(22, 3);
  std::mt19937_64 rng(22);
  EXPECT_THROW(calibrate_intrinsics(views(s, s.camera, rng), s.camera), DegenerateDataError);
  // Eight views of the board at one orientation, only moved sideways.
  HandEyeScene flat = make_hand_eye_scene(23, 1);
  const Pose first = flat.base_T_ee[0];
  flat.base_T_ee.clear();
  for (int i = 0; i < 8; ++i) {
    Pose p = first;
    p.translation() += Eigen::Vector3d(0.002 * i, -0.001 * i, 0);
    flat.base_T_ee.push_back(p);
  }
  try {
    calibrate_intrinsics(views(flat, flat.camera, rng), flat.camera);
    FAIL() << "one orientation accepted";
  } catch (const DegenerateDataError& e) {
    EXPECT_NE(std::string(e.what()).find("too little rotation"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace dock6d::calibration
