// Build errors (issue 14): the physical robot differs from its nominal model
// (camera mount, encoder zero offsets, module connections, intrinsics and
// lens), drawn from build_seed alone; the robot reports only the nominal
// model, ground truth reports the build.
#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "world/sim/sim_world.hpp"

namespace dock6d::world::sim {
namespace {

using Iso = Eigen::Isometry3d;
constexpr double kDeg = M_PI / 180.0;

WorldOptions world_with(const std::map<std::string, double>& build_terms,
                        std::uint64_t build_seed = 7, std::uint64_t seed = 3) {
  WorldOptions opt = load_world_options(default_world_path());
  opt.noise = noise_with_terms(opt, "ideal", build_terms);
  opt.seed = seed;
  opt.build_seed = build_seed;
  return opt;
}

const std::map<std::string, double> kBuilt = {
    {"build_camera_mount_deg", 1.5},   {"build_camera_mount_m", 0.003},
    {"build_joint_offset_deg", 1.0},   {"build_connection_deg", 0.5},
    {"build_connection_m", 0.0005},    {"build_focal_relative", 0.02},
    {"build_principal_point_px", 8.0}, {"build_k1_mean", -0.08},
    {"build_k1_sigma", 0.04}};

double angle_between(const Iso& a, const Iso& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

TEST(BuildErrors, ZeroSizesDrawNothingAndKeepTheNominalRobot) {
  // hardware_like without build terms: the build seed changes nothing at all.
  WorldOptions a = load_world_options(default_world_path());
  a.noise = noise_profile(a, "hardware_like");
  WorldOptions b = a;
  b.build_seed = 12345;
  auto wa = SimWorld::create(a), wb = SimWorld::create(b);
  EXPECT_FALSE(wa->build_truth().has_errors);
  for (double o : wa->build_truth().joint_zero_offsets_rad) EXPECT_EQ(o, 0.0);
  EXPECT_TRUE(wa->build_truth().camera_in_end_dock.isApprox(wa->chain().camera_in_end_dock, 0));
  for (int k = 0; k < 20; ++k) {
    wa->wait(1.0 / 15);
    wb->wait(1.0 / 15);
    EXPECT_EQ(wa->joint_positions(), wb->joint_positions());
    auto fa = wa->camera_frame(), fb = wb->camera_frame();
    ASSERT_EQ(fa.has_value(), fb.has_value());
    if (fa) {
      EXPECT_EQ(cv::norm(fa->image, fb->image, cv::NORM_INF), 0.0);
    }
  }
  EXPECT_EQ(wa->true_camera_intrinsics().fx, wb->true_camera_intrinsics().fx);
  EXPECT_EQ(wa->true_camera_intrinsics().distortion, wa->camera_intrinsics().distortion);
}

TEST(BuildErrors, EncodersReadAngleAndOffsetAndServosHoldTheReading) {
  auto w = SimWorld::create(world_with({{"build_joint_offset_deg", 1.0}}));
  const auto offsets = w->build_truth().joint_zero_offsets_rad;
  ASSERT_EQ(static_cast<int>(offsets.size()), w->chain().dof());
  double rms = 0;
  for (double o : offsets) rms += o * o;
  rms = std::sqrt(rms / static_cast<double>(offsets.size()));
  EXPECT_GT(rms, 0.1 * kDeg);
  EXPECT_LT(rms, 4.0 * kDeg);
  w->wait(0.2);
  const Eigen::VectorXd q = w->joint_positions(), t = w->true_joint_positions();
  for (std::size_t i = 0; i < offsets.size(); ++i)
    EXPECT_NEAR(q[static_cast<Eigen::Index>(i)] - t[static_cast<Eigen::Index>(i)], offsets[i],
                1e-12);
  // A command is what the encoder reads when the servo is there: the link
  // itself stands off by the offset.
  Eigen::VectorXd target = q;
  target[0] += 10 * kDeg;
  w->command_joints(target, 1.0);
  w->wait(1.5);
  EXPECT_NEAR(w->joint_positions()[0], target[0], 0.2 * kDeg);
  EXPECT_NEAR(w->true_joint_positions()[0], target[0] - offsets[0], 0.2 * kDeg);
}

TEST(BuildErrors, OneBuildSeedIsOneRobotInEveryRun) {
  auto a = SimWorld::create(world_with(kBuilt, 7, 1));
  auto b = SimWorld::create(world_with(kBuilt, 7, 2));
  auto c = SimWorld::create(world_with(kBuilt, 8, 1));
  const BuildTruth ta = a->build_truth(), tb = b->build_truth(), tc = c->build_truth();
  EXPECT_TRUE(ta.has_errors);
  EXPECT_EQ(ta.joint_zero_offsets_rad, tb.joint_zero_offsets_rad);
  EXPECT_TRUE(ta.camera_mount_error.isApprox(tb.camera_mount_error, 0));
  EXPECT_EQ(ta.fx, tb.fx);
  EXPECT_EQ(ta.cy, tb.cy);
  EXPECT_EQ(ta.distortion, tb.distortion);
  ASSERT_EQ(ta.connection_errors.size(), tb.connection_errors.size());
  for (std::size_t m = 0; m < ta.connection_errors.size(); ++m)
    EXPECT_TRUE(ta.connection_errors[m].isApprox(tb.connection_errors[m], 0));
  // Another build seed: another robot.
  EXPECT_NE(ta.joint_zero_offsets_rad, tc.joint_zero_offsets_rad);
  EXPECT_NE(ta.fx, tc.fx);
  EXPECT_NE(ta.distortion[0], tc.distortion[0]);
  EXPECT_FALSE(ta.camera_mount_error.isApprox(tc.camera_mount_error, 1e-6));
  // The robot reports the nominal model whatever the build.
  EXPECT_EQ(a->camera_intrinsics().fx, c->camera_intrinsics().fx);
  EXPECT_EQ(a->camera_intrinsics().distortion, std::vector<double>(5, 0.0));
  EXPECT_TRUE(a->chain().camera_in_end_dock.isApprox(c->chain().camera_in_end_dock, 0));
  EXPECT_NE(a->true_camera_intrinsics().fx, a->camera_intrinsics().fx);
  // Sizes as asked (loose: one draw each).
  const Iso& e = ta.camera_mount_error;
  EXPECT_LT(e.translation().norm(), 0.015);
  EXPECT_LT(Eigen::AngleAxisd(e.linear()).angle(), 6 * kDeg);
  EXPECT_GT(e.translation().norm(), 0.0);
  EXPECT_LT(ta.distortion[0], 0.1);
  EXPECT_GT(ta.distortion[0], -0.3);
}

// The nominal chain's end dock at joint angles q (table frame), with each
// connection multiplied by errors[m] when given.
Iso end_dock_fk(const model::Chain& chain, const WorldOptions& opt, double rig_rad,
                const Eigen::VectorXd& q, const std::vector<Iso>* errors) {
  Iso f = Iso(Eigen::AngleAxisd(rig_rad, Eigen::Vector3d::UnitZ())) *
          Eigen::Translation3d(opt.bar.half_length_m, 0, opt.pivot.height_m) * chain.base_mount;
  int qi = 0;
  for (std::size_t m = 0; m < chain.modules.size(); ++m) {
    if (m > 0) f = f * chain.connections[m] * (errors ? (*errors)[m] : Iso::Identity());
    for (const auto& j : chain.modules[m].joints)
      f = f * j.origin * Iso(Eigen::AngleAxisd(q[qi++], j.axis));
    f = f * chain.modules[m].dock_b;
  }
  return f;
}

TEST(BuildErrors, ConnectionsAreOffTheNominalMating) {
  const WorldOptions opt =
      world_with({{"build_connection_deg", 0.5}, {"build_connection_m", 5e-4}});
  auto w = SimWorld::create(opt);
  ASSERT_GE(w->chain().modules.size(), 2u);
  const BuildTruth b = w->build_truth();
  ASSERT_EQ(b.connection_errors.size(), w->chain().modules.size());
  EXPECT_TRUE(b.connection_errors[0].isApprox(Iso::Identity(), 0)) << "the base mount stays";
  EXPECT_GT(b.connection_errors[1].translation().norm(), 1e-5);
  const Eigen::VectorXd q = w->true_joint_positions();
  const TruthSnapshot t = w->truth();
  const Iso built = end_dock_fk(w->chain(), opt, t.rig_angle_rad, q, &b.connection_errors);
  const Iso nominal = end_dock_fk(w->chain(), opt, t.rig_angle_rad, q, nullptr);
  EXPECT_LT((built.translation() - t.end_dock_in_table.translation()).norm(), 1e-5);
  EXPECT_LT(angle_between(built, t.end_dock_in_table), 1e-4);
  EXPECT_GT((nominal.translation() - t.end_dock_in_table.translation()).norm(), 1e-4);
}

// Corners of the tag (tag frame, x right, y down) in OpenCV pixels through
// the camera at `camera_in_table` with pinhole `k` and lens `dist`.
std::vector<cv::Point2d> tag_corners(const Iso& tag_in_table, double size, const Iso& camera,
                                     double fx, double fy, double cx, double cy,
                                     const std::vector<double>& dist) {
  const double h = size / 2;
  std::vector<cv::Point3d> obj;
  for (const auto& c : {Eigen::Vector3d(-h, h, 0), Eigen::Vector3d(h, h, 0),
                        Eigen::Vector3d(h, -h, 0), Eigen::Vector3d(-h, -h, 0)}) {
    const Eigen::Vector3d p = camera.inverse() * tag_in_table * c;
    obj.emplace_back(p.x(), p.y(), p.z());
  }
  std::vector<cv::Point2d> img;
  const cv::Matx33d K(fx, 0, cx, 0, fy, cy, 0, 0, 1);
  cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, dist, img);
  return img;
}

// Mean distance from each detected corner to the nearest of `expected`.
double corner_error(const std::vector<cv::Point2d>& detected,
                    const std::vector<cv::Point2d>& expected) {
  double sum = 0;
  for (const auto& d : detected) {
    double best = 1e9;
    for (const auto& e : expected) best = std::min(best, cv::norm(d - e));
    sum += best;
  }
  return sum / static_cast<double>(detected.size());
}

TEST(BuildErrors, TheTagIsSeenThroughTheTrueMountIntrinsicsAndLens) {
  // Larger than hardware_built, so that the nominal model misses by far.
  WorldOptions opt = world_with({{"build_camera_mount_deg", 4.0},
                                 {"build_camera_mount_m", 0.005},
                                 {"build_focal_relative", 0.03},
                                 {"build_principal_point_px", 15.0},
                                 {"build_k1_mean", -0.1},
                                 {"build_k1_sigma", 0.0}});
  {
    // Stand the target where the start pose's camera looks (its optical
    // axis at the height of the target's top face).
    auto probe = SimWorld::create(opt);
    const TruthSnapshot t0 = probe->truth();
    const Eigen::Vector3d o = t0.camera_in_table.translation();
    const Eigen::Vector3d z = t0.camera_in_table.linear().col(2);
    ASSERT_LT(z.z(), -0.3) << "the camera looks down at the start";
    const double top = t0.target_dock_in_table.translation().z();
    const Eigen::Vector3d hit = o + (top - o.z()) / z.z() * z;
    opt.target.position_m.x() = hit.x() - opt.target_module.tag_center_in_dock_m.x();
    opt.target.position_m.y() = hit.y();
  }
  auto w = SimWorld::create(opt);
  std::optional<CameraFrame> f;
  for (int i = 0; i < 20 && !f; ++i) {
    w->wait(1.0 / 15);
    f = w->camera_frame();
  }
  ASSERT_TRUE(f.has_value());
  const Scene sc = w->scene();
  const BuildTruth b = w->build_truth();
  const TruthSnapshot t = w->truth();
  // The camera in ground truth sits on the true mount.
  EXPECT_TRUE(sc.camera_in_table.isApprox(t.camera_in_table, 1e-12));
  const Iso end_dock = t.camera_in_table * b.camera_in_end_dock.inverse();
  const Iso nominal_camera = end_dock * w->chain().camera_in_end_dock;
  EXPECT_GT((nominal_camera.translation() - t.camera_in_table.translation()).norm(), 1e-4);

  cv::Mat grey;
  cv::cvtColor(f->image, grey, cv::COLOR_BGR2GRAY);
  apriltag_family_t* family = tag36h11_create();
  apriltag_detector_t* td = apriltag_detector_create();
  apriltag_detector_add_family(td, family);
  td->quad_decimate = 1;
  image_u8_t im{grey.cols, grey.rows, static_cast<int32_t>(grey.step), grey.data};
  zarray_t* dets = apriltag_detector_detect(td, &im);
  std::vector<cv::Point2d> detected;
  for (int i = 0; i < zarray_size(dets); ++i) {
    apriltag_detection_t* d;
    zarray_get(dets, i, &d);
    if (d->id != opt.target_module.tag_id) continue;
    for (int c = 0; c < 4; ++c) detected.emplace_back(d->p[c][0] - 0.5, d->p[c][1] - 0.5);
  }
  apriltag_detections_destroy(dets);
  apriltag_detector_destroy(td);
  tag36h11_destroy(family);
  ASSERT_EQ(detected.size(), 4u) << "the tag is in view at the start";

  const auto nk = w->camera_intrinsics();
  const auto truth_px = tag_corners(sc.tag.pose, sc.tag.size_m, t.camera_in_table, b.fx, b.fy, b.cx,
                                    b.cy, b.distortion);
  const auto nominal_px = tag_corners(sc.tag.pose, sc.tag.size_m, nominal_camera, nk.fx, nk.fy,
                                      nk.cx, nk.cy, nk.distortion);
  const double e_true = corner_error(detected, truth_px);
  const double e_nominal = corner_error(detected, nominal_px);
  EXPECT_LT(e_true, 1.0) << "where the true build puts it";
  EXPECT_GT(e_nominal, 5.0) << "not where the nominal model says";
  EXPECT_GT(e_nominal, 5 * e_true);
  std::printf("tag corners: %.2f px from the true build, %.2f px from the nominal model\n", e_true,
              e_nominal);
}

// Lowers the S-bent arm (the dock test's) onto the target, latches, and
// returns the target dock in the end dock frame just before and just after.
std::pair<Iso, Iso> latch_on_target(SimWorld& w) {
  const auto bend = [](double b) {
    Eigen::VectorXd q(6);
    q << -b, 0, b, b, 0, -b;
    return q * kDeg;
  };
  w.wait(0.2);
  w.command_joints(bend(29), 0.1);
  for (int i = 0; i < 300 && !w.dock_status().contact; ++i) w.wait(0.01);
  w.wait(0.1);
  const TruthSnapshot a = w.truth();
  w.command_latch(true);
  const TruthSnapshot b = w.truth();
  return {a.end_dock_in_table.inverse() * a.target_dock_in_table,
          b.end_dock_in_table.inverse() * b.target_dock_in_table};
}

TEST(BuildErrors, ALatchIsANewConnectionWithANewError) {
  WorldOptions opt = world_with({{"build_connection_deg", 0.5}, {"build_connection_m", 5e-4}});
  opt.arm.initial_joints_deg = {-40, 0, 40, 40, 0, -40};
  auto w = SimWorld::create(opt);
  const auto [before, after] = latch_on_target(*w);
  ASSERT_TRUE(w->dock_status().latched) << w->dock_status().message;
  const BuildTruth b = w->build_truth();
  ASSERT_EQ(b.latch_errors.size(), 1u);
  const Iso& e = b.latch_errors[0];
  EXPECT_GT(e.translation().norm(), 1e-5);
  EXPECT_LT(e.translation().norm(), 3e-3);
  // The latch seats the module off where it stood by exactly that error.
  EXPECT_TRUE(after.isApprox(e * before, 1e-9));
  // Without build errors the latch holds the module where it stands.
  opt.noise = noise_profile(opt, "ideal");
  auto n = SimWorld::create(opt);
  const auto [nb, na] = latch_on_target(*n);
  ASSERT_TRUE(n->dock_status().latched);
  EXPECT_TRUE(n->build_truth().latch_errors.empty());
  EXPECT_TRUE(na.isApprox(nb, 1e-12));
}

}  // namespace
}  // namespace dock6d::world::sim
