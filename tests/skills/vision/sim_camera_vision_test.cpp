// The sim's camera renderer and the vision skills agree: a tag and a marker
// drawn by world/sim at known poses are found by TagDetector and
// BlobTracker where the geometry says (catches a pixel-convention or frame
// mismatch between the two sides).
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>

#include "skills/vision/blob_tracker.hpp"
#include "skills/vision/tag_detector.hpp"
#include "world/sim/camera_renderer.hpp"
#include "world/sim/scene.hpp"
#include "world/sim/world_options.hpp"

namespace dock6d {
namespace {

constexpr double kDeg = M_PI / 180;

// What the detector is told of the sim camera `cam`: its true pinhole `pm`
// (no distortion).
world::CameraIntrinsics pinhole_intrinsics(const world::sim::CameraOptions& cam,
                                           const world::sim::PinholeModel& pm) {
  return {.width_px = cam.width_px,
          .height_px = cam.height_px,
          .fx = pm.fx,
          .fy = pm.fy,
          .cx = pm.cx,
          .cy = pm.cy,
          .distortion = {}};
}

TEST(SimCameraVision, RenderedTagAndMarkerAreFoundWhereTheGeometrySays) {
  world::sim::CameraOptions cam;
  const world::sim::PinholeModel pm = world::sim::pinhole(cam);
  world::CameraIntrinsics k = pinhole_intrinsics(cam, pm);

  skills::vision::TagDetectorOptions o;
  o.tag_size_m = 0.04;
  o.expected_tag_id = 0;
  skills::vision::TagDetector detector(o, k);
  skills::vision::BlobTracker tracker;
  world::sim::SceneRenderer renderer(0);

  // Camera 0.35 m above the table looking down (camera z = -table z), the
  // tag lying on the table, tilted a little as on the C-3 wedge.
  Eigen::Isometry3d camera_in_table = Eigen::Isometry3d::Identity();
  camera_in_table.translation() = Eigen::Vector3d(0.0, 0.0, 0.35);
  camera_in_table.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  double worst_t = 0, worst_r = 0, worst_r_frontal = 0, worst_blob = 0;
  for (double tilt : {0.0, 15.0, 25.0}) {
    for (double yaw : {0.0, 0.8}) {
      world::sim::Scene scene;
      scene.has_tag = true;
      scene.camera_in_table = camera_in_table;
      // Tag frame z into the face: for a face-up tag, tag z = -table z.
      Eigen::Isometry3d tag = Eigen::Isometry3d::Identity();
      tag.translation() = Eigen::Vector3d(0.03, -0.02, 0.001 + 0.02 * std::sin(tilt * kDeg));
      tag.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                      Eigen::AngleAxisd(tilt * kDeg, Eigen::Vector3d::UnitY()) *
                      Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
                         .toRotationMatrix();
      scene.tag.pose = tag;
      scene.tag.size_m = 0.04;
      scene.marker.pose = tag;
      scene.marker.pose.translation() += tag.linear() * Eigen::Vector3d(0.07, 0, 0);
      scene.marker.size_m = 0.03;

      cv::Mat img(cam.height_px, cam.width_px, CV_8UC3);
      renderer.render(scene, camera_in_table, pm, img);

      const Eigen::Isometry3d truth = camera_in_table.inverse() * tag;
      std::string why;
      const auto seen = detector.detect(img, &why);
      ASSERT_TRUE(seen) << why << " tilt " << tilt << " yaw " << yaw;
      const double te = (seen->tag_in_camera.translation() - truth.translation()).norm();
      const double re =
          Eigen::AngleAxisd(seen->tag_in_camera.rotation().transpose() * truth.rotation()).angle();
      std::printf("  tilt %4.1f yaw %.1f: %.2f mm %.2f deg, reprojection %.2f px\n", tilt, yaw,
                  te * 1e3, re / kDeg, seen->reprojection_error_px);
      worst_t = std::max(worst_t, te);
      // Facing the camera, a 57 px tag's tilt is weakly observable (a 4 deg
      // tilt moves its corners by ~0.2 px): bounded separately.
      (tilt == 0 ? worst_r_frontal : worst_r) = std::max(tilt == 0 ? worst_r_frontal : worst_r, re);

      const Eigen::Vector3d m = camera_in_table.inverse() * scene.marker.pose.translation();
      const cv::Point2d marker_px(k.fx * m.x() / m.z() + k.cx, k.fy * m.y() / m.z() + k.cy);
      const auto blob = tracker.track(img);
      ASSERT_TRUE(blob.seen);
      worst_blob = std::max(worst_blob, cv::norm(blob.centroid_px - marker_px));
    }
  }
  std::printf(
      "sim renderer -> vision at 0.35 m: tag translation error max %.2f mm, rotation max %.2f deg "
      "tilted, %.2f deg facing the camera; marker centroid error max %.2f px\n",
      worst_t * 1e3, worst_r / kDeg, worst_r_frontal / kDeg, worst_blob);
  EXPECT_LT(worst_t, 2e-3);
  EXPECT_LT(worst_r, 1 * kDeg);
  EXPECT_LT(worst_r_frontal, 5 * kDeg);
  EXPECT_LT(worst_blob,
            1.0);  // the projected centre of a tilted square is not its centroid, but close
}

// The sim's full sensor (true lens distortion, blur, pixel noise as in a
// hardware_like profile) against the detector given the same distortion.
TEST(SimCameraVision, DistortedNoisySensorFramesGiveThePose) {
  world::sim::CameraOptions cam;
  cam.distortion = {-0.12, 0.03, 0.0005, -0.0004, 0.0};
  world::sim::NoiseProfile noise;
  noise.pixel_noise_sigma = 3;
  noise.blur_sigma_px = 0.6;
  const world::sim::PinholeModel pm = world::sim::pinhole(cam);
  world::CameraIntrinsics k = pinhole_intrinsics(cam, pm);
  k.distortion = cam.distortion;
  world::CameraIntrinsics k_naive = k;
  k_naive.distortion.clear();

  skills::vision::TagDetectorOptions o;
  o.tag_size_m = 0.04;
  o.expected_tag_id = 0;
  skills::vision::TagDetector detector(o, k), naive(o, k_naive);
  world::sim::CameraSensor sensor(cam, noise, 0, 42);

  Eigen::Isometry3d camera_in_table = Eigen::Isometry3d::Identity();
  camera_in_table.translation() = Eigen::Vector3d(0.0, 0.0, 0.30);
  camera_in_table.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  double worst_t = 0, worst_r = 0, worst_naive_t = 0;
  for (const Eigen::Vector2d& at :
       {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.11, 0.07), Eigen::Vector2d(-0.12, -0.06)}) {
    world::sim::Scene scene;
    scene.has_tag = true;
    scene.camera_in_table = camera_in_table;
    Eigen::Isometry3d tag = Eigen::Isometry3d::Identity();
    tag.translation() = Eigen::Vector3d(at.x(), at.y(), 0.01);
    tag.linear() = (Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()) *
                    Eigen::AngleAxisd(25 * kDeg, Eigen::Vector3d::UnitX()) *
                    Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
                       .toRotationMatrix();
    scene.tag.pose = tag;
    scene.tag.size_m = 0.04;
    scene.marker.size_m = 0;
    const cv::Mat img = sensor.capture(scene, 1.0);
    const Eigen::Isometry3d truth = camera_in_table.inverse() * tag;
    std::string why;
    const auto seen = detector.detect(img, &why);
    ASSERT_TRUE(seen) << why;
    const auto seen_naive = naive.detect(img, &why);
    ASSERT_TRUE(seen_naive) << why;
    worst_t = std::max(worst_t, (seen->tag_in_camera.translation() - truth.translation()).norm());
    worst_naive_t = std::max(
        worst_naive_t, (seen_naive->tag_in_camera.translation() - truth.translation()).norm());
    worst_r = std::max(
        worst_r,
        Eigen::AngleAxisd(seen->tag_in_camera.rotation().transpose() * truth.rotation()).angle());
  }
  std::printf(
      "sim sensor (k1 -0.12, blur 0.6, noise 3) at 0.3 m: translation max %.2f mm (%.2f mm "
      "ignoring "
      "distortion), rotation max %.2f deg\n",
      worst_t * 1e3, worst_naive_t * 1e3, worst_r / kDeg);
  EXPECT_LT(worst_t, 2e-3);
  EXPECT_LT(worst_r, 1.5 * kDeg);
  EXPECT_GT(worst_naive_t, 2 * worst_t);
}

}  // namespace
}  // namespace dock6d
