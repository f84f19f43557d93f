// Choosing where to look from (skills/locate/view_choice.hpp): the marker's
// place from its blob, the tag's guesses around it, and the choice on the
// frame of C-1 near (table1_jitter.yaml, seed 20001) at the locate that could
// not see the tag: the view the camera had (the nearest of all, no move) is
// predicted to have the tag behind the arm and is not chosen; the chosen
// view shows the whole tag in the sim's renderer, and the detector finds it;
// with the chosen view marked as failed (a retry after target_lost) another
// one is chosen.
#include "skills/locate/view_choice.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "app/mission_run.hpp"
#include "app/scenario.hpp"
#include "skills/docking/dock_path.hpp"
#include "skills/vision/blob_tracker.hpp"
#include "skills/vision/tag_detector.hpp"
#include "tests/support/near_locate_world.hpp"
#include "world/design_camera.hpp"
#include "world/sim/sim_world.hpp"

namespace dock6d::skills::locate {
namespace {

// The design's camera (640x480, 65 deg).
world::CameraIntrinsics intrinsics() { return world::design_camera(); }

// A camera 0.25 m over a level marker, looking down and a little aslant.
Pose camera_looking_down() {
  Pose c = Pose::Identity();
  c.linear() = (Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  c.translation() = Eigen::Vector3d(0.3, 0.1, 0.25);
  return c;
}

TEST(ViewChoice, MarkerPointFromItsBlobArea) {
  const world::CameraIntrinsics k = intrinsics();
  const Pose camera = camera_looking_down();
  const Eigen::Vector3d marker(0.33, 0.11, 0.0);  // on the table, z up
  constexpr double kSize = 0.024;
  // The square's image: its corners projected, its area by the shoelace.
  std::vector<cv::Point2f> corners;
  for (const auto& [dx, dy] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
    const Eigen::Vector3d p = camera.inverse() * (marker + Eigen::Vector3d(dx, dy, 0) * kSize / 2);
    corners.emplace_back(static_cast<float>(k.fx * p.x() / p.z() + k.cx),
                         static_cast<float>(k.fy * p.y() / p.z() + k.cy));
  }
  const double area = cv::contourArea(corners);
  const Eigen::Vector3d c = camera.inverse() * marker;
  const Eigen::Vector2d centroid(k.fx * c.x() / c.z() + k.cx, k.fy * c.y() / c.z() + k.cy);
  bool ok = false;
  const Eigen::Vector3d m =
      marker_point_from_blob(camera, k, centroid, area, kSize, Eigen::Vector3d::UnitZ(), &ok);
  ASSERT_TRUE(ok);
  EXPECT_LT((m - marker).norm(), 0.002) << m.transpose();
  // A face turned away (the normal along the ray) gives nothing.
  marker_point_from_blob(camera, k, centroid, area, kSize, -Eigen::Vector3d::UnitZ(), &ok);
  EXPECT_FALSE(ok);
}

TEST(ViewChoice, TagGuessesLieAroundTheMarker) {
  const world::CameraIntrinsics k = intrinsics();
  const Pose camera = camera_looking_down();
  MarkerSheet sheet;
  sheet.marker_in_dock = Eigen::Vector3d(-0.026, 0, 0);
  // The tag 17 mm along the dock's x, face up (tag z into the module).
  Pose tag_in_dock = Pose::Identity();
  tag_in_dock.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  tag_in_dock.translation() = Eigen::Vector3d(0.017, 0, 0);
  sheet.dock_in_tag = tag_in_dock.inverse();
  const Eigen::Vector2d centroid(330, 250);
  const std::vector<Pose> guesses =
      tag_guesses_from_marker(camera, k, centroid, 900, sheet, Eigen::Vector3d::UnitZ(), 8);
  ASSERT_EQ(guesses.size(), 8u);
  const Eigen::Vector3d marker =
      marker_point_from_blob(camera, k, centroid, 900, 0.024, Eigen::Vector3d::UnitZ());
  for (const Pose& g : guesses) {
    const Eigen::Vector3d d = g.translation() - marker;
    EXPECT_NEAR(d.norm(), 0.043, 1e-9);  // 17 + 26 mm
    EXPECT_NEAR(d.z(), 0, 1e-9);         // in the marker's level plane
    EXPECT_NEAR(g.linear().col(2).z(), -1, 1e-9);
  }
  // Spread all round: opposite guesses on opposite sides.
  EXPECT_NEAR((guesses[0].translation() + guesses[4].translation() - 2 * marker).norm(), 0, 1e-9);
}

TEST(ViewChoice, CandidatesKeepTheMarkerOnTheOpticalAxis) {
  const Pose camera = camera_looking_down();
  const Eigen::Vector3d aim(0.36, 0.14, 0.0);
  const std::vector<ViewCandidate> c = view_candidates(camera, aim, {});
  ASSERT_EQ(c.size(), 4u + 9u * 4u);
  EXPECT_TRUE(c[0].camera.isApprox(camera));
  for (const ViewCandidate& v : c) {
    if (!v.aimed) continue;
    const Eigen::Vector3d a = v.camera.inverse() * aim;
    EXPECT_NEAR(a.head<2>().norm(), 0, 1e-9);
    EXPECT_NEAR(a.z(), (aim - camera.translation()).norm() + v.back_m, 1e-9);
  }
}

// C-1 near, seed 20001, as at its first locate (see self_occlusion_test.cpp).
struct NearLocate {
  std::unique_ptr<world::sim::SimWorld> world;
  world::CameraIntrinsics k;
  Eigen::VectorXd q;
  Pose tag_in_base;  // the truth, for the cross-checks only
  std::vector<Pose> guesses;
  Eigen::Vector3d marker;
  Eigen::Vector3d up;
};

NearLocate near_locate() {
  NearLocate n;
  n.world = testing::near_world_at_locate();
  n.k = n.world->camera_intrinsics();
  n.q = n.world->joint_positions();
  const world::kinematics::ChainKinematics kin(n.world->chain());
  const Pose base_in_table = n.world->truth().end_dock_in_table * kin.end_dock(n.q).inverse();
  n.tag_in_base = base_in_table.inverse() * n.world->scene().tag.pose;
  // What the skill sees: the marker's blob in the frame.
  vision::BlobTracker blobs;
  const vision::BlobObservation b = blobs.track(n.world->render_camera_ideal());
  EXPECT_TRUE(b.seen);
  const skills::TargetModuleInfo t = tools::target_info(n.world->options().target_module);
  n.up = n.world->rig().pivot_axis;
  const Eigen::Vector2d centroid(b.centroid_px.x, b.centroid_px.y);
  n.guesses = tag_guesses_from_marker(kin.camera(n.q), n.k, centroid, b.area_px,
                                      {t.marker_size_m, t.marker_in_dock, t.dock_in_tag}, n.up);
  n.marker =
      marker_point_from_blob(kin.camera(n.q), n.k, centroid, b.area_px, t.marker_size_m, n.up);
  return n;
}

bool tag_detected_at(const NearLocate& n, const Eigen::VectorXd& q) {
  world::sim::WorldOptions opt = n.world->options();
  opt.arm.initial_joints_deg.clear();
  for (int i = 0; i < q.size(); ++i) opt.arm.initial_joints_deg.push_back(q[i] * 180 / M_PI);
  const auto w = world::sim::SimWorld::create(opt);
  w->wait(0.2);
  vision::TagDetectorOptions to;
  to.tag_size_m = opt.target_module.tag_size_m;
  to.expected_tag_id = opt.target_module.tag_id;
  vision::TagDetector detector(to, w->camera_intrinsics());
  return detector.detect(w->render_camera_ideal()).has_value();
}

TEST(ViewChoiceRendered, AViewWithTheTagBehindTheArmIsNotChosen) {
  const NearLocate n = near_locate();
  ASSERT_EQ(n.guesses.size(), 12u);
  const world::kinematics::ChainKinematics kin(n.world->chain());
  const ArmView arm{kin, n.world->chain(), n.q, n.k, 0.04, n.up, n.marker};
  // From where the camera is, the true tag is partly behind the end module
  // (and out of the image), and so are the guesses.
  EXPECT_TRUE(predict_tag_view(kin, n.world->chain(), n.q, n.k, n.tag_in_base, 0.04).occluded());
  EXPECT_TRUE(worst_prediction(arm, n.q, n.guesses, {}).occluded());
  EXPECT_FALSE(tag_detected_at(n, n.q));

  auto tracker = docking::make_tracking_solver(kin);
  const std::vector<ViewCandidate> candidates =
      view_candidates(kin.camera(n.q), n.marker, ViewCandidateOptions{});
  const ViewChoice c = choose_view(arm, n.guesses, candidates, {}, *tracker);
  ASSERT_TRUE(c.ok()) << c.summary();
  // Candidate 0 is the view as it is (no move: the nearest in joint space);
  // it and every other candidate with the tag predicted behind the arm are
  // left out.
  EXPECT_GE(c.occluded, 1) << c.summary();
  for (const ChosenView& v : c.usable) {
    EXPECT_NE(v.index, 0);
    EXPECT_TRUE(worst_prediction(arm, v.q, n.guesses, {}).clear()) << v.index;
  }
  // What the prediction promised: from the chosen view the true tag is in
  // the image, clear of the arm, and the detector finds it.
  EXPECT_TRUE(
      predict_tag_view(kin, n.world->chain(), c.best().q, n.k, n.tag_in_base, 0.04).clear());
  EXPECT_TRUE(tag_detected_at(n, c.best().q));
}

TEST(ViewChoiceRendered, AFailedViewIsNotChosenAgain) {
  const NearLocate n = near_locate();
  const world::kinematics::ChainKinematics kin(n.world->chain());
  const ArmView arm{kin, n.world->chain(), n.q, n.k, 0.04, n.up, n.marker};
  auto tracker = docking::make_tracking_solver(kin);
  const std::vector<ViewCandidate> candidates =
      view_candidates(kin.camera(n.q), n.marker, ViewCandidateOptions{});
  const ViewChoice first = choose_view(arm, n.guesses, candidates, {kin.camera(n.q)}, *tracker);
  ASSERT_TRUE(first.ok()) << first.summary();
  // The retry after target_lost at the first choice: that view is excluded.
  const std::vector<Pose> failed{kin.camera(n.q), first.best().camera};
  const ViewChoice retry = choose_view(arm, n.guesses, candidates, failed, *tracker);
  ASSERT_TRUE(retry.ok()) << retry.summary();
  EXPECT_GT(retry.excluded, first.excluded);
  EXPECT_FALSE(same_view(retry.best().camera, first.best().camera));
  EXPECT_FALSE(same_view(retry.best().camera, kin.camera(n.q)));
  // Every usable view of the first choice, excluded in turn: none left.
  std::vector<Pose> all = failed;
  for (const ChosenView& v : first.usable) all.push_back(v.camera);
  const ViewChoice none = choose_view(arm, n.guesses, candidates, all, *tracker);
  EXPECT_FALSE(none.ok());
  EXPECT_NE(none.summary().find("0 usable"), std::string::npos) << none.summary();
}

}  // namespace
}  // namespace dock6d::skills::locate
