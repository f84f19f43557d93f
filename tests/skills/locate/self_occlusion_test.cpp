// The arm's own links in front of its camera (skills/locate/self_occlusion.hpp):
// constructed geometry (a box between the camera and the tag covers it, moved
// aside or behind the tag it does not; a box over half the tag covers half),
// the chain's boxes from forward kinematics, and a cross-check against the
// sim's renderer on the frame of C-1 near (table1_jitter.yaml, seed 20001)
// at the locate that could not see the tag: where the arm's link hides part
// of the tag.
#include "skills/locate/self_occlusion.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "app/mission_run.hpp"
#include "app/scenario.hpp"
#include "tests/support/near_locate_world.hpp"
#include "world/design_camera.hpp"
#include "world/sim/camera_renderer.hpp"
#include "world/sim/sim_world.hpp"
#include "world/sim/world_options.hpp"

namespace dock6d::skills::locate {
namespace {

const std::string kSrc = DOCK6D_SOURCE_DIR;

// The design's camera (640x480, 65 deg).
world::CameraIntrinsics intrinsics() { return world::design_camera(); }

Pose at(double x, double y, double z) {
  Pose p = Pose::Identity();
  p.translation() = Eigen::Vector3d(x, y, z);
  return p;
}

LinkBox box_at(double x, double y, double z, double edge = 0.05) {
  return {at(x, y, z), Eigen::Vector3d::Constant(edge), 0, 2};
}

// The camera at the origin looking along +z (the base frame is the camera's
// OpenCV frame), the tag 0.3 m ahead facing it (tag z into the tag: +z).
const Pose kCamera = Pose::Identity();
const Pose kTag = at(0, 0, 0.3);
constexpr double kTagSize = 0.04;

TEST(SelfOcclusion, ABoxBetweenCameraAndTagCoversIt) {
  const TagViewPrediction p =
      predict_tag_view(kCamera, {box_at(0, 0, 0.1)}, intrinsics(), kTag, kTagSize);
  EXPECT_TRUE(p.in_image());
  EXPECT_TRUE(p.occluded());
  EXPECT_FALSE(p.clear());
  // The box (50 mm at 0.1 m) hides more than the tag's 50 mm region at 0.3 m.
  EXPECT_DOUBLE_EQ(p.covered_fraction, 1.0);
  EXPECT_EQ(p.corners_covered, 4);
  EXPECT_EQ(p.covering_module, 0);
  EXPECT_EQ(p.covering_link, 2);
}

TEST(SelfOcclusion, TheBoxMovedAsideOrBehindTheTagLeavesItClear) {
  for (const LinkBox& b : {box_at(0.1, 0, 0.1), box_at(0, -0.08, 0.1), box_at(0, 0, 0.4)}) {
    const TagViewPrediction p = predict_tag_view(kCamera, {b}, intrinsics(), kTag, kTagSize);
    EXPECT_TRUE(p.clear()) << b.center.translation().transpose();
    EXPECT_EQ(p.covered_fraction, 0);
    EXPECT_EQ(p.covering_module, -1);
  }
}

TEST(SelfOcclusion, ABoxOverTheLowerHalfCoversHalf) {
  // A slab at 0.15 m whose top edge lies on the line of sight to the tag's
  // centre line (image y = cy): it hides the region's y > 0 half exactly.
  TagViewOptions exact;
  exact.cover_margin_px = 0;
  const LinkBox slab{at(0, 0.05, 0.15), Eigen::Vector3d(0.2, 0.1, 0.01), 1, 1};
  const TagViewPrediction p =
      predict_tag_view(kCamera, {slab}, intrinsics(), kTag, kTagSize, exact);
  EXPECT_DOUBLE_EQ(p.covered_fraction, 0.5);
  EXPECT_EQ(p.corners_covered, 2);
  EXPECT_TRUE(p.in_image());
  // A margin around the box's outline: 6 px at 0.3 m is 3.6 mm, past the
  // next row of the grid (5 mm apart, the first 2.5 mm from the edge).
  TagViewOptions wide;
  wide.cover_margin_px = 6;
  const TagViewPrediction m = predict_tag_view(kCamera, {slab}, intrinsics(), kTag, kTagSize, wide);
  EXPECT_DOUBLE_EQ(m.covered_fraction, 0.6);
}

TEST(SelfOcclusion, ATagOutOfTheImageIsNotInImageButNotCovered) {
  const TagViewPrediction side =
      predict_tag_view(kCamera, {}, intrinsics(), at(0.3, 0, 0.3), kTagSize);
  EXPECT_FALSE(side.in_image());
  EXPECT_FALSE(side.occluded());
  EXPECT_EQ(side.outside_fraction, 1.0);
  const TagViewPrediction behind =
      predict_tag_view(kCamera, {}, intrinsics(), at(0, 0, -0.3), kTagSize);
  EXPECT_FALSE(behind.in_front);
  EXPECT_FALSE(behind.clear());
  // Half over the lower edge of the image.
  const double y_edge = (479 - 10 - 239.5) / intrinsics().fy * 0.3;
  const TagViewPrediction cut =
      predict_tag_view(kCamera, {}, intrinsics(), at(0, y_edge, 0.3), kTagSize);
  EXPECT_FALSE(cut.in_image());
  EXPECT_EQ(cut.corners_in_image, 2);
  EXPECT_NEAR(cut.outside_fraction, 0.5, 0.1);
}

TEST(SelfOcclusion, SegmentAgainstATurnedBox) {
  LinkBox b{at(0, 0, 1), Eigen::Vector3d(0.2, 0.02, 0.02), 0, 0};
  b.center.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  // Turned 90 deg about z: long along y now.
  EXPECT_TRUE(segment_hits_box({0, 0.08, 0}, {0, 0.08, 2}, b, 0));
  EXPECT_FALSE(segment_hits_box({0.08, 0, 0}, {0.08, 0, 2}, b, 0));
  EXPECT_TRUE(segment_hits_box({0.015, 0, 0}, {0.015, 0, 2}, b, 0.01));  // within the margin
  EXPECT_FALSE(segment_hits_box({0, 0, 0}, {0, 0, 0.9}, b, 0));          // stops short
  EXPECT_FALSE(segment_hits_box({0, 0, 0}, {0, 0, 2}, b, 0, 0.6));       // starts past it
}

TEST(SelfOcclusion, LinkBoxesFollowTheKinematics) {
  const world::sim::WorldOptions opt =
      world::sim::load_world_options(kSrc + "/missions/worlds/default.yaml");
  const world::kinematics::ChainKinematics kin(opt.arm.chain);
  // All zero: the arm hangs straight down from the base, every box centred
  // on the base's z axis, each lower than the one before.
  const std::vector<LinkBox> boxes = link_boxes(kin, opt.arm.chain, Eigen::VectorXd::Zero(6));
  ASSERT_EQ(boxes.size(), 8u);
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    EXPECT_NEAR(boxes[i].center.translation().head<2>().norm(), 0, 1e-9) << i;
    if (i > 0) {
      EXPECT_LT(boxes[i].center.translation().z(), boxes[i - 1].center.translation().z());
    }
  }
  EXPECT_EQ(boxes[4].module, 1);
  EXPECT_EQ(boxes[4].link, 0);
  EXPECT_THROW(link_boxes(kin, opt.arm.chain, Eigen::VectorXd::Zero(5)), std::invalid_argument);
}

using dock6d::testing::near_world_at_locate;

struct RenderCheck {
  int points = 0;     // grid points of the tag region inside the image
  int agree = 0;      // where prediction and renderer agree
  int predicted = 0;  // covered by the prediction
  int rendered = 0;   // an arm box drawn over the tag in the renderer
  TagViewPrediction prediction;
};

// Renders the scene with and without the arm's boxes: a pixel of the tag
// region that differs is an arm link in front of the tag.
RenderCheck check_against_renderer(const world::sim::SimWorld& world) {
  const world::sim::Scene scene = world.scene();
  world::sim::Scene no_arm = scene;
  no_arm.boxes.clear();
  no_arm.decal_box = -1;
  const world::kinematics::ChainKinematics kin(world.chain());
  const Eigen::VectorXd q = world.true_joint_positions();
  const std::vector<LinkBox> boxes = link_boxes(kin, world.chain(), q);
  // The arm's boxes are the ones the chain's boxes are (same pose in the
  // table frame); keep every other box.
  const world::TruthSnapshot truth = world.truth();
  const Pose base_in_table = truth.end_dock_in_table * kin.end_dock(q).inverse();
  for (std::size_t i = 0; i < scene.boxes.size(); ++i) {
    const bool arm = std::any_of(boxes.begin(), boxes.end(), [&](const LinkBox& b) {
      return ((base_in_table * b.center).translation() - scene.boxes[i].pose.translation()).norm() <
             1e-6;
    });
    if (arm) continue;
    if (static_cast<int>(i) == scene.decal_box)
      no_arm.decal_box = static_cast<int>(no_arm.boxes.size());
    no_arm.boxes.push_back(scene.boxes[i]);
  }
  EXPECT_EQ(scene.boxes.size() - no_arm.boxes.size(), boxes.size());
  const world::sim::SceneRenderer renderer(world.options().target_module.tag_id);
  const world::sim::PinholeModel pk = world::sim::pinhole(world.options().camera);
  const world::CameraIntrinsics k = world.true_camera_intrinsics();
  cv::Mat with(k.height_px, k.width_px, CV_8UC3), without(k.height_px, k.width_px, CV_8UC3);
  renderer.render(scene, truth.camera_in_table, pk, with);
  renderer.render(no_arm, truth.camera_in_table, pk, without);

  const Pose tag = base_in_table.inverse() * scene.tag.pose;
  const Pose camera = kin.camera(q);
  const double tag_size = world.options().target_module.tag_size_m;
  TagViewOptions exact;
  exact.cover_margin_px = 0;
  RenderCheck r;
  r.prediction = predict_tag_view(kin, world.chain(), q, k, tag, tag_size, exact);
  const double half = 0.5 * tag_size * exact.border_scale;
  constexpr int kGrid = 20;
  for (int i = 0; i < kGrid; ++i) {
    for (int j = 0; j < kGrid; ++j) {
      const Eigen::Vector3d point = tag * Eigen::Vector3d(half * (2.0 * (i + 0.5) / kGrid - 1),
                                                          half * (2.0 * (j + 0.5) / kGrid - 1), 0);
      const Eigen::Vector3d pc = camera.inverse() * point;
      const int u = static_cast<int>(std::lround(k.fx * pc.x() / pc.z() + k.cx));
      const int v = static_cast<int>(std::lround(k.fy * pc.y() / pc.z() + k.cy));
      if (pc.z() <= 0 || u < 0 || v < 0 || u >= k.width_px || v >= k.height_px) continue;
      const bool rendered = with.at<cv::Vec3b>(v, u) != without.at<cv::Vec3b>(v, u);
      const double length = (point - camera.translation()).norm();
      const bool predicted = std::any_of(boxes.begin(), boxes.end(), [&](const LinkBox& b) {
        return segment_hits_box(camera.translation(), point, b, 0, exact.near_m / length);
      });
      ++r.points;
      r.agree += rendered == predicted;
      r.predicted += predicted;
      r.rendered += rendered;
    }
  }
  return r;
}

TEST(SelfOcclusionRendered, AgreesWithTheRendererWhereTheArmHidesTheTag) {
  const auto world = near_world_at_locate();
  const RenderCheck r = check_against_renderer(*world);
  // Part of the tag region is drawn, part of it under the end module.
  EXPECT_GT(r.points, 200);
  EXPECT_GT(r.rendered, 10) << "the arm no longer hides the tag here; the test lost its point";
  EXPECT_GE(r.agree, r.points - 2) << r.predicted << " predicted, " << r.rendered << " rendered";
  EXPECT_TRUE(r.prediction.occluded());
  EXPECT_FALSE(r.prediction.in_image());
  EXPECT_EQ(r.prediction.covering_module, 1);  // the end module (its half next to the camera)
}

TEST(SelfOcclusionRendered, AgreesWithTheRendererWhereNothingHidesTheTag) {
  // The view locate moves to there (skills/locate/view_choice.hpp: aimed at
  // the marker; the joints its IK gave): the end module out of the line of
  // sight.
  const auto world =
      near_world_at_locate({1.39055, -0.04226, -1.36293, -1.57080, -0.35696, 1.55514});
  const RenderCheck r = check_against_renderer(*world);
  EXPECT_GT(r.points, 200);
  EXPECT_EQ(r.rendered, 0);
  EXPECT_EQ(r.predicted, 0);
}

}  // namespace
}  // namespace dock6d::skills::locate
