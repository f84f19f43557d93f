// The AprilTag detector on rendered tags at known poses: the pixel-centre
// convention, the frame convention, pose accuracy over the working range
// (measured figures are printed), distortion, noise, id gating, determinism.
#include "skills/vision/tag_detector.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "tests/support/synthetic_scene.hpp"

namespace dock6d::skills::vision {
namespace {

using test_vision::SceneTag;
using test_vision::tag_pose;

constexpr double kDeg = M_PI / 180;
constexpr double kTag = 0.04;  // DESIGN.md: tag about 40 mm

double rotation_error_deg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.rotation().transpose() * b.rotation()).angle() / kDeg;
}

// A tag d metres out, tilted up to 0.6 rad either way, spun anywhere and
// off the optical axis by up to a tenth of d.
Eigen::Isometry3d random_tag_pose(cv::RNG& rng, double d) {
  return tag_pose(d, rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6), rng.uniform(-3.1, 3.1),
                  rng.uniform(-0.1, 0.1) * d, rng.uniform(-0.1, 0.1) * d);
}

TagDetectorOptions options(int id = 3) {
  TagDetectorOptions o;
  o.tag_size_m = kTag;
  o.expected_tag_id = id;
  return o;
}

class TagDetectorTest : public ::testing::Test {
 protected:
  world::CameraIntrinsics k_ = test_vision::default_intrinsics();
  test_vision::SceneRenderer renderer_;
};

// Random poses; the corners reported (library corners minus
// detector_corner_offset_px) must match the projected true corners with no
// bias in OpenCV's convention.
TEST_F(TagDetectorTest, CornersFollowOpenCvConventionAfterCorrection) {
  struct Config {
    float decimate;
    bool refine;
    double max_bias;
  };
  for (const Config c : {Config{1, true, 0.05}, Config{2, true, 0.05}, Config{1, false, 0.1},
                         Config{2, false, 0.1}}) {
    TagDetectorOptions o = options();
    o.quad_decimate = c.decimate;
    o.refine_edges = c.refine;
    o.refine_photometric = false;  // the library's own corners
    TagDetector det(o, k_);
    cv::RNG rng(5);
    double sx = 0, sy = 0, sq = 0;
    int n = 0;
    for (int i = 0; i < 30; ++i) {
      const double d = rng.uniform(0.15, 0.5);
      const auto T = random_tag_pose(rng, d);
      const auto tag = det.detect(renderer_.render(k_, {{3, kTag, T}}, {}));
      ASSERT_TRUE(tag) << i;
      const auto truth = test_vision::true_corners(k_, kTag, T);
      for (int j = 0; j < 4; ++j) {
        const cv::Point2d e = tag->corners_px[j] - truth[j];
        sx += e.x;
        sy += e.y;
        sq += e.dot(e);
        ++n;
      }
    }
    std::printf(
        "decimate %.0f refine %d: corner bias after correction x %+.3f y %+.3f px, rms %.3f px\n",
        c.decimate, int(c.refine), sx / n, sy / n, std::sqrt(sq / n));
    EXPECT_LT(std::abs(sx / n), c.max_bias) << c.decimate << " " << c.refine;
    EXPECT_LT(std::abs(sy / n), c.max_bias) << c.decimate << " " << c.refine;
    if (c.refine) {
      EXPECT_LT(std::sqrt(sq / n), 0.15);
    }
  }
  // Without the correction the bias is half a pixel: the test above would
  // fail if the detector forgot it.
  EXPECT_DOUBLE_EQ(detector_corner_offset_px(options()), 0.5);
}

// The photometric refinement (default on) on the same kind of poses: no
// bias and several times smaller corner errors than the library's corners.
TEST_F(TagDetectorTest, PhotometricRefinementSharpensCorners) {
  TagDetectorOptions plain_options = options();
  plain_options.refine_photometric = false;
  TagDetector refined(options(), k_), plain(plain_options, k_);
  cv::RNG rng(9);
  double sq_refined = 0, sq_plain = 0, bias_x = 0, bias_y = 0;
  int n = 0;
  for (int i = 0; i < 20; ++i) {
    const double d = rng.uniform(0.15, 0.6);
    const auto T = random_tag_pose(rng, d);
    test_vision::SceneOptions so;
    so.noise_sigma = 3;
    so.noise_seed = unsigned(i + 1);
    const cv::Mat img = renderer_.render(k_, {{3, kTag, T}}, {}, so);
    const auto a = refined.detect(img);
    const auto b = plain.detect(img);
    ASSERT_TRUE(a && b) << i;
    EXPECT_TRUE(a->photometric_refined) << i;
    EXPECT_FALSE(b->photometric_refined);
    const auto truth = test_vision::true_corners(k_, kTag, T);
    for (int j = 0; j < 4; ++j) {
      const cv::Point2d ea = a->corners_px[j] - truth[j], eb = b->corners_px[j] - truth[j];
      sq_refined += ea.dot(ea);
      sq_plain += eb.dot(eb);
      bias_x += ea.x;
      bias_y += ea.y;
      ++n;
    }
  }
  const double rms_refined = std::sqrt(sq_refined / n), rms_plain = std::sqrt(sq_plain / n);
  std::printf(
      "noise 3, 0.15-0.6 m: corner RMS %.3f px refined vs %.3f px library (bias %+.3f %+.3f)\n",
      rms_refined, rms_plain, bias_x / n, bias_y / n);
  EXPECT_LT(rms_refined, 0.5 * rms_plain);
  EXPECT_LT(std::abs(bias_x / n), 0.02);
  EXPECT_LT(std::abs(bias_y / n), 0.02);
}

// A tag whose white margin is cut by the frame: samples outside are skipped
// (or the refinement gives up and keeps the library's corners); either way
// the corners stay right.
TEST_F(TagDetectorTest, PhotometricRefinementSafeAtTheFrameEdge) {
  TagDetector det(options(), k_);
  // Near the left edge: part of the white margin is cut off.
  const auto T = tag_pose(0.2, 0, 0, 0, -0.1055, 0);  // black border 3 px from the edge
  const auto tag = det.detect(renderer_.render(k_, {{3, kTag, T}}, {}));
  if (!tag) GTEST_SKIP() << "not detected this close to the edge";
  const auto truth = test_vision::true_corners(k_, kTag, T);
  for (int j = 0; j < 4; ++j) EXPECT_LT(cv::norm(tag->corners_px[j] - truth[j]), 0.5) << j;
}

TEST_F(TagDetectorTest, FrameConventionUprightTagFacingCameraIsIdentity) {
  TagDetector det(options(), k_);
  const auto T = tag_pose(0.3, 0, 0, 0, 0.05, -0.02);  // right of and above the axis
  const auto tag = det.detect(renderer_.render(k_, {{3, kTag, T}}, {}));
  ASSERT_TRUE(tag);
  EXPECT_LT(rotation_error_deg(tag->tag_in_camera, Eigen::Isometry3d::Identity()), 3.0);
  EXPECT_NEAR(tag->tag_in_camera.translation().x(), 0.05, 1e-3);
  EXPECT_NEAR(tag->tag_in_camera.translation().y(), -0.02, 1e-3);
  EXPECT_NEAR(tag->tag_in_camera.translation().z(), 0.3, 1e-3);
  // Corner 0 is the printed tag's bottom-left, corner 2 its top-right.
  EXPECT_LT(tag->corners_px[0].x, tag->corners_px[2].x);
  EXPECT_GT(tag->corners_px[0].y, tag->corners_px[2].y);
  // A spin about the normal shows up as a rotation about camera z.
  const auto spun = tag_pose(0.3, 0, 0, 30 * kDeg);
  const auto tag2 = det.detect(renderer_.render(k_, {{3, kTag, spun}}, {}));
  ASSERT_TRUE(tag2);
  const Eigen::AngleAxisd aa(tag2->tag_in_camera.rotation());
  EXPECT_NEAR(aa.angle(), 30 * kDeg, 2 * kDeg);
  EXPECT_GT(aa.axis().z(), 0.99);
}

// The working range: 0.15-1.0 m, tilts 0-40 deg about several axes, spins,
// off-axis positions. Tolerances are the measured worst cases rounded up.
TEST_F(TagDetectorTest, PoseAccuracyOverWorkingRange) {
  TagDetector det(options(), k_);
  struct Band {
    double d;
    double max_t_mm;           // translation, any tilt
    double max_r_tilted_deg;   // rotation, tilts 20 and 40 deg
    double max_r_frontal_deg;  // rotation, facing the camera (the weak case)
    int min_detected;          // of 24
  };
  // Beyond 0.4 m a 40 mm tag is under 50 px wide and its rotation can be
  // ambiguous (the two planar solutions swap): there, a flipped pose must
  // have the truth as its alternative; facing the camera, rotation is weakly
  // observable (frontal bound).
  // Measured with the default options (quad_decimate 2, quad_sigma 0.8,
  // photometric refinement for tags of 30 px and more), noise-free: worst
  // cases rounded up. Beyond 0.6 m the tag is under 35 px and the decimated
  // quad search misses some (15/24 found at 0.8 m, 10/24 at 1.0 m;
  // quad_decimate 1 finds them all at ~2x the cost, see docs/performance.md),
  // and the corners of those found are poorer (no refinement there).
  const Band bands[] = {{0.15, 0.2, 0.3, 0.5, 24},  {0.25, 0.3, 0.2, 0.5, 24},
                        {0.40, 1.0, 0.3, 1.0, 24},  {0.60, 4.0, 0.5, 2.0, 24},
                        {0.80, 35.0, 15, 15.0, 12}, {1.00, 40.0, 10.0, 15.0, 8}};
  std::printf("distance  detected  trans max/mean (mm)  rot tilted max  rot frontal max (deg)\n");
  for (const Band& b : bands) {
    int detected = 0, flips = 0;
    double t_max = 0, t_sum = 0, r_tilted = 0, r_frontal = 0;
    for (double tilt : {0.0, 20.0, 40.0})
      for (int axis = 0; axis < 4; ++axis)
        for (double spin : {0.0, 0.7}) {
          const double t = tilt * kDeg;
          const double tx[] = {t, 0, -t, 0.7 * t}, ty[] = {0, t, 0, -0.7 * t};
          const auto T = tag_pose(b.d, tx[axis], ty[axis], spin, 0.02 * b.d, -0.03 * b.d);
          const auto tag = det.detect(renderer_.render(k_, {{3, kTag, T}}, {}));
          if (!tag) continue;
          ++detected;
          const double te = (tag->tag_in_camera.translation() - T.translation()).norm() * 1e3;
          const double bound = tilt == 0 ? b.max_r_frontal_deg : b.max_r_tilted_deg;
          double re = rotation_error_deg(tag->tag_in_camera, T);
          // When the pose flipped, the other planar solution must be the truth.
          if (re > bound && tag->alternative_tag_in_camera) {
            const double alt = rotation_error_deg(*tag->alternative_tag_in_camera, T);
            std::printf(
                "  %.2f m tilt %2.0f axis %d spin %.1f: off by %.1f deg, the alternative by %.2f "
                "deg\n",
                b.d, tilt, axis, spin, re, alt);
            ++flips;
            re = std::min(re, alt);
          }
          t_max = std::max(t_max, te);
          t_sum += te;
          double& r_worst = tilt == 0 ? r_frontal : r_tilted;
          r_worst = std::max(r_worst, re);
          EXPECT_LT(tag->reprojection_error_px, 1.0);
        }
    std::printf("%5.2f m   %2d/24     %6.2f / %5.2f        %6.2f          %6.2f    (%d flipped)\n",
                b.d, detected, t_max, t_sum / std::max(detected, 1), r_tilted, r_frontal, flips);
    if (b.d <= 0.25) {
      EXPECT_EQ(flips, 0) << b.d;
    }
    EXPECT_GE(detected, b.min_detected) << b.d;
    EXPECT_LT(t_max, b.max_t_mm) << b.d;
    EXPECT_LT(r_tilted, b.max_r_tilted_deg) << b.d;
    EXPECT_LT(r_frontal, b.max_r_frontal_deg) << b.d;
  }
}

// A 40 mm tag at 1 m, tilted 20 deg: with full-resolution quads (no blur)
// the detector's pose flips (measured: 38.7 deg off); a prior on the tag's
// normal picks the alternative, which is right within a few degrees.
TEST_F(TagDetectorTest, NormalPriorResolvesTheFlip) {
  TagDetectorOptions o = options();
  o.quad_decimate = 1;
  o.quad_sigma = 0;
  o.refine_photometric = false;  // (the refinement avoids this flip)
  TagDetector det(o, k_);
  const auto T = tag_pose(1.0, 0, 20 * kDeg, 0, 0.02, -0.03);
  const auto tag = det.detect(renderer_.render(k_, {{3, kTag, T}}, {}));
  ASSERT_TRUE(tag);
  ASSERT_TRUE(tag->alternative_tag_in_camera);
  EXPECT_GT(rotation_error_deg(tag->tag_in_camera, T), 20);
  const Eigen::Vector3d prior =
      (T.linear() * Eigen::AngleAxisd(15 * kDeg, Eigen::Vector3d::UnitX()))
          .col(2);  // the truth's normal, roughly (15 deg off)
  const Eigen::Isometry3d& picked = pose_nearest_normal(*tag, prior);
  EXPECT_LT(rotation_error_deg(picked, T), 3.0);
  // With the flipped normal as prior, the flipped one is chosen.
  EXPECT_EQ(&pose_nearest_normal(*tag, tag->tag_in_camera.linear().col(2)), &tag->tag_in_camera);
}

TEST_F(TagDetectorTest, DistortionIsUndistortedBeforePoseEstimation) {
  world::CameraIntrinsics kd = k_;
  kd.distortion = {-0.28, 0.09, 0.001, -0.0008, 0.0};  // strong barrel, a cheap wide lens
  TagDetector aware(options(), kd);
  TagDetector naive(options(), k_);  // same image, distortion ignored
  double aware_max = 0, naive_max = 0;
  for (double x : {-0.12, 0.0, 0.12}) {
    const auto T = tag_pose(0.3, 30 * kDeg, 0, 0.3, x, 0.07);  // towards the image corners
    const cv::Mat img = renderer_.render(kd, {{3, kTag, T}}, {});
    const auto a = aware.detect(img);
    const auto b = naive.detect(img);
    ASSERT_TRUE(a && b) << x;
    aware_max = std::max(aware_max, (a->tag_in_camera.translation() - T.translation()).norm());
    naive_max = std::max(naive_max, (b->tag_in_camera.translation() - T.translation()).norm());
    EXPECT_LT(rotation_error_deg(a->tag_in_camera, T), 1.5) << x;
    EXPECT_LT(a->reprojection_error_px, 0.5);
    // The undistorted corners lie further out than the barrel-distorted ones.
    if (x != 0) {
      EXPECT_GT(std::abs(a->undistorted_corners_px[0].x - kd.cx),
                std::abs(a->corners_px[0].x - kd.cx));
    }
  }
  std::printf(
      "distorted lens at 0.3 m: translation error %.2f mm undistorting, %.2f mm ignoring it\n",
      aware_max * 1e3, naive_max * 1e3);
  EXPECT_LT(aware_max, 1.5e-3);
  EXPECT_GT(naive_max, 5 * aware_max);
}

TEST_F(TagDetectorTest, RobustToPixelNoise) {
  TagDetector det(options(), k_);
  double t_max = 0, r_max = 0;
  int detected = 0;
  for (unsigned seed = 1; seed <= 12; ++seed) {
    const auto T = tag_pose(0.25, (seed % 3) * 15 * kDeg, 20 * kDeg, seed * 0.4, 0.01, 0.0);
    test_vision::SceneOptions o;
    o.noise_sigma = 8;
    o.noise_seed = seed;
    const auto tag = det.detect(renderer_.render(k_, {{3, kTag, T}}, {}, o));
    if (!tag) continue;
    ++detected;
    EXPECT_EQ(tag->hamming, 0);
    t_max = std::max(t_max, (tag->tag_in_camera.translation() - T.translation()).norm() * 1e3);
    r_max = std::max(r_max, rotation_error_deg(tag->tag_in_camera, T));
  }
  std::printf(
      "noise sigma 8 at 0.25 m: %d/12 detected, translation max %.2f mm, rotation max %.2f deg\n",
      detected, t_max, r_max);
  EXPECT_EQ(detected, 12);
  EXPECT_LT(t_max, 2.0);
  EXPECT_LT(r_max, 3.0);
}

TEST_F(TagDetectorTest, WrongIdRejectedAndExpectedIdPickedAmongSeveral) {
  const cv::Mat one = renderer_.render(k_, {{5, kTag, tag_pose(0.3, 0.2, 0.1)}}, {});
  TagDetector want3(options(3), k_);
  std::string why;
  EXPECT_FALSE(want3.detect(one, &why));
  EXPECT_NE(why.find("saw only id 5"), std::string::npos) << why;

  const cv::Mat two = renderer_.render(k_,
                                       {{5, kTag, tag_pose(0.3, 0.2, 0.1, 0, -0.06, 0)},
                                        {3, kTag, tag_pose(0.3, -0.2, 0, 0, 0.06, 0)}},
                                       {});
  const auto tag = want3.detect(two, &why);
  ASSERT_TRUE(tag) << why;
  EXPECT_EQ(tag->id, 3);
  EXPECT_NEAR(tag->tag_in_camera.translation().x(), 0.06, 2e-3);

  TagDetector any(options(-1), k_);
  const auto all = any.detect_all(two);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].id, 3);
  EXPECT_EQ(all[1].id, 5);
}

TEST_F(TagDetectorTest, NothingSeenSaysSo) {
  TagDetector det(options(), k_);
  std::string why;
  cv::Mat blank(480, 640, CV_8UC3, cv::Scalar(120, 115, 110));
  cv::rectangle(blank, cv::Rect(200, 150, 80, 80), cv::Scalar(20, 20, 20),
                cv::FILLED);  // a black square is no tag
  EXPECT_FALSE(det.detect(blank, &why));
  EXPECT_EQ(why, "no tag36h11 tag seen");
  EXPECT_TRUE(det.detect_all(blank).empty());
}

TEST_F(TagDetectorTest, DeterministicAndAcceptsGrey) {
  TagDetector det(options(), k_);
  const cv::Mat img = renderer_.render(k_, {{3, kTag, tag_pose(0.4, 0.3, -0.2, 1.0)}}, {});
  const auto a = det.detect(img);
  const auto b = det.detect(img);
  cv::Mat grey;
  cv::cvtColor(img, grey, cv::COLOR_BGR2GRAY);
  const auto c = det.detect(grey);
  ASSERT_TRUE(a && b && c);
  EXPECT_TRUE(a->tag_in_camera.isApprox(b->tag_in_camera, 0));
  EXPECT_TRUE(a->tag_in_camera.isApprox(c->tag_in_camera, 0));
  EXPECT_EQ(a->corners_px, c->corners_px);
}

// Regression: with quad_decimate 1 and quad_sigma > 0 the library blurs the
// image it is handed in place; a grey input must come back untouched and
// repeated detections must agree.
TEST_F(TagDetectorTest, InputImageIsNotModified) {
  TagDetectorOptions o = options();
  o.quad_sigma = 0.8f;
  TagDetector det(o, k_);
  cv::Mat grey;
  cv::cvtColor(renderer_.render(k_, {{3, kTag, tag_pose(0.3, 0.4, 0.1)}}, {}), grey,
               cv::COLOR_BGR2GRAY);
  const cv::Mat before = grey.clone();
  const auto a = det.detect(grey);
  const auto b = det.detect(grey);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(cv::norm(grey, before, cv::NORM_INF), 0);
  EXPECT_EQ(a->decision_margin, b->decision_margin);
  EXPECT_EQ(a->corners_px, b->corners_px);
}

TEST_F(TagDetectorTest, BadOptionsAndIntrinsicsAreRejected) {
  TagDetectorOptions o = options();
  o.tag_size_m = 0;
  EXPECT_THROW(TagDetector(o, k_), std::invalid_argument);
  o = options();
  o.max_hamming = 3;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("max_hamming"), std::string::npos);
  world::CameraIntrinsics bad = k_;
  bad.fx = 0;
  EXPECT_THROW(TagDetector(options(), bad), std::invalid_argument);
  bad = k_;
  bad.distortion = {0.1, 0.2};
  EXPECT_THROW(TagDetector(options(), bad), std::invalid_argument);
  TagDetector det(options(), k_);
  EXPECT_THROW(det.detect(cv::Mat(10, 10, CV_32F)), std::invalid_argument);
  // The library itself crashes on images a few pixels high: refused.
  for (const cv::Size s : {cv::Size(1, 1), cv::Size(640, 2), cv::Size(640, 4), cv::Size(15, 480)})
    EXPECT_THROW(det.detect(cv::Mat(s, CV_8UC1, cv::Scalar(0))), std::invalid_argument) << s;
  EXPECT_TRUE(det.detect_all(cv::Mat(16, 16, CV_8UC1, cv::Scalar(0))).empty());
}

}  // namespace
}  // namespace dock6d::skills::vision
