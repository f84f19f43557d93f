// The neon-green blob tracker: exact centroids and areas, the error E
// (+infinity when nothing is seen), the largest blob winning, robustness to
// noise and colours that are not the marker.
#include "skills/vision/blob_tracker.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <opencv2/imgproc.hpp>

#include "tests/support/synthetic_scene.hpp"

namespace dock6d::skills::vision {
namespace {

const cv::Scalar kNeon(20, 255, 57);  // #39FF14 in BGR

cv::Mat grey_frame() { return cv::Mat(480, 640, CV_8UC3, cv::Scalar(120, 115, 110)); }

TEST(BlobTracker, RectangleCentroidAndAreaAreExact) {
  BlobTracker tracker;
  // Odd and even sizes, odd offsets (not multiples of the downsampling).
  for (const cv::Rect r : {cv::Rect(101, 57, 31, 17), cv::Rect(400, 300, 20, 20),
                           cv::Rect(3, 5, 9, 11), cv::Rect(611, 451, 29, 29)}) {
    cv::Mat img = grey_frame();
    cv::rectangle(img, r, kNeon, cv::FILLED);
    const BlobObservation b = tracker.track(img);
    ASSERT_TRUE(b.seen) << r;
    EXPECT_NEAR(b.centroid_px.x, r.x + (r.width - 1) / 2.0, 1e-9) << r;
    EXPECT_NEAR(b.centroid_px.y, r.y + (r.height - 1) / 2.0, 1e-9) << r;
    EXPECT_DOUBLE_EQ(b.area_px, r.area()) << r;
    EXPECT_EQ(b.bounding_box, r);
    EXPECT_NEAR(b.offset_x_px, b.centroid_px.x - 319.5, 1e-12);
    EXPECT_NEAR(b.offset_y_px, b.centroid_px.y - 239.5, 1e-12);
  }
}

TEST(BlobTracker, ErrorIsSignedImageXOffsetAndInfiniteWhenNothingSeen) {
  BlobTracker tracker;
  cv::Mat img = grey_frame();
  BlobObservation none = tracker.track(img);
  EXPECT_FALSE(none.seen);
  EXPECT_TRUE(std::isinf(none.error_px()) && none.error_px() > 0);
  EXPECT_TRUE(std::isinf(none.signed_error_x_px()) && none.signed_error_x_px() > 0);
  EXPECT_TRUE(std::isinf(none.signed_error_px()) && none.signed_error_px() > 0);
  EXPECT_TRUE(std::isinf(none.offset_norm_px()));

  // A blob 40.5 px left of centre and 20 px below it.
  cv::rectangle(img, cv::Rect(270, 250, 19, 19), kNeon, cv::FILLED);  // centre (279, 259)
  const BlobObservation b = tracker.track(img);
  ASSERT_TRUE(b.seen);
  EXPECT_NEAR(b.signed_error_x_px(), -40.5, 1e-9);
  EXPECT_NEAR(b.signed_error_px(), -40.5, 1e-9);
  EXPECT_NEAR(b.error_px(), 40.5, 1e-9);
  EXPECT_NEAR(b.offset_y_px, 19.5, 1e-9);
  EXPECT_NEAR(b.offset_norm_px(), std::hypot(40.5, 19.5), 1e-9);

  // Offsets from another centre (e.g. the principal point).
  const BlobObservation c = tracker.track(img, cv::Point2d(300, 200));
  EXPECT_NEAR(c.offset_x_px, -21, 1e-9);
  EXPECT_NEAR(c.offset_y_px, 59, 1e-9);
}

TEST(BlobTracker, ErrorAxisCanBeImageY) {
  BlobTrackerOptions o;
  o.error_axis = ErrorAxis::kImageY;
  BlobTracker tracker(o);
  cv::Mat img = grey_frame();
  cv::rectangle(img, cv::Rect(270, 250, 19, 19), kNeon, cv::FILLED);  // centre (279, 259)
  const BlobObservation b = tracker.track(img);
  EXPECT_NEAR(b.signed_error_px(), 19.5, 1e-9);
  EXPECT_NEAR(b.error_px(), 19.5, 1e-9);
  EXPECT_NEAR(b.signed_error_x_px(), -40.5, 1e-9);
}

TEST(BlobTracker, LargestBlobWins) {
  BlobTracker tracker;
  cv::Mat img = grey_frame();
  cv::rectangle(img, cv::Rect(50, 50, 30, 30), kNeon, cv::FILLED);
  cv::circle(img, cv::Point(500, 350), 25, kNeon, cv::FILLED);  // ~1960 px > 900 px
  const BlobObservation b = tracker.track(img);
  ASSERT_TRUE(b.seen);
  EXPECT_NEAR(b.centroid_px.x, 500, 0.05);
  EXPECT_NEAR(b.centroid_px.y, 350, 0.05);
  EXPECT_NEAR(b.area_px, M_PI * 25 * 25, 0.03 * M_PI * 25 * 25);
}

TEST(BlobTracker, IgnoresOtherColoursAndSpecks) {
  BlobTracker tracker;
  cv::Mat img = grey_frame();
  cv::rectangle(img, cv::Rect(10, 10, 60, 60), cv::Scalar(255, 255, 255), cv::FILLED);  // white
  cv::rectangle(img, cv::Rect(100, 10, 60, 60), cv::Scalar(30, 30, 220), cv::FILLED);   // red
  cv::rectangle(img, cv::Rect(200, 10, 60, 60), cv::Scalar(220, 60, 30), cv::FILLED);   // blue
  cv::rectangle(img, cv::Rect(300, 10, 60, 60), cv::Scalar(20, 240, 240), cv::FILLED);  // yellow
  cv::rectangle(img, cv::Rect(400, 10, 60, 60), cv::Scalar(110, 130, 110),
                cv::FILLED);                                                         // grey-green
  cv::rectangle(img, cv::Rect(500, 10, 60, 60), cv::Scalar(5, 40, 10), cv::FILLED);  // dark green
  // Isolated single green pixels (sensor specks) are not a blob.
  for (int i = 0; i < 40; ++i) img.at<cv::Vec3b>(200 + 5 * i, 37 + 13 * i) = cv::Vec3b(20, 255, 57);
  EXPECT_FALSE(tracker.track(img).seen);
}

TEST(BlobTracker, ShadedMarkerStillFound) {
  BlobTracker tracker;
  cv::Mat img = grey_frame();
  cv::rectangle(img, cv::Rect(300, 200, 40, 40), cv::Scalar(12, 150, 34),
                cv::FILLED);  // 60 % exposure
  const BlobObservation b = tracker.track(img);
  ASSERT_TRUE(b.seen);
  EXPECT_NEAR(b.centroid_px.x, 319.5, 1e-9);
}

TEST(BlobTracker, RobustToPixelNoise) {
  BlobTracker tracker;
  test_vision::SceneRenderer renderer;
  const auto k = test_vision::default_intrinsics();
  const cv::Rect r(350, 180, 24, 16);
  double worst = 0;
  for (unsigned seed = 1; seed <= 10; ++seed) {
    test_vision::SceneOptions o;
    o.noise_sigma = 12;  // heavier than the hardware_like profile's few grey levels
    o.noise_seed = seed;
    const cv::Mat img = renderer.render(k, {}, {{r}}, o);
    const BlobObservation b = tracker.track(img);
    ASSERT_TRUE(b.seen) << seed;
    worst = std::max(worst, std::hypot(b.centroid_px.x - (r.x + (r.width - 1) / 2.0),
                                       b.centroid_px.y - (r.y + (r.height - 1) / 2.0)));
    EXPECT_NEAR(b.area_px, r.area(), 0.1 * r.area()) << seed;
  }
  EXPECT_LT(worst, 1.0) << "centroid error under noise sigma 12";
  RecordProperty("worst_centroid_error_px_noise12", std::to_string(worst));
}

TEST(BlobTracker, DownsamplingDoesNotChangeTheAnswer) {
  BlobTrackerOptions full;
  full.downsample = 1;
  BlobTrackerOptions quarter;
  quarter.downsample = 4;
  BlobTracker a(full), b, c(quarter);
  cv::Mat img = grey_frame();
  cv::ellipse(img, cv::Point(211, 133), cv::Size(37, 21), 30, 0, 360, kNeon, cv::FILLED);
  const BlobObservation ra = a.track(img), rb = b.track(img), rc = c.track(img);
  ASSERT_TRUE(ra.seen && rb.seen && rc.seen);
  EXPECT_NEAR(ra.centroid_px.x, rb.centroid_px.x, 1e-9);
  EXPECT_NEAR(ra.centroid_px.y, rb.centroid_px.y, 1e-9);
  EXPECT_NEAR(ra.centroid_px.x, rc.centroid_px.x, 1e-9);
  EXPECT_DOUBLE_EQ(ra.area_px, rb.area_px);
  EXPECT_DOUBLE_EQ(ra.area_px, rc.area_px);
}

TEST(BlobTracker, TinyAndSubImagesWork) {
  BlobTrackerOptions o;
  o.min_area_px = 1;
  o.open_kernel_px = 0;
  BlobTracker t(o);
  for (const cv::Size s : {cv::Size(1, 1), cv::Size(2, 1), cv::Size(640, 1), cv::Size(3, 5)}) {
    const BlobObservation b = t.track(cv::Mat(s, CV_8UC3, kNeon));
    ASSERT_TRUE(b.seen) << s;
    EXPECT_DOUBLE_EQ(b.area_px, s.area()) << s;
    EXPECT_NEAR(b.centroid_px.x, (s.width - 1) / 2.0, 1e-9) << s;
  }
  // A non-continuous view into a bigger frame.
  cv::Mat big = grey_frame();
  cv::Mat view = big(cv::Rect(1, 1, 301, 201));
  cv::rectangle(view, cv::Rect(10, 10, 20, 20), kNeon, cv::FILLED);
  BlobTracker d;
  const BlobObservation b = d.track(view);
  ASSERT_TRUE(b.seen);
  EXPECT_NEAR(b.centroid_px.x, 19.5, 1e-9);
  EXPECT_NEAR(b.offset_x_px, 19.5 - 150, 1e-9);
}

TEST(BlobTracker, BadOptionsAndImagesAreRejected) {
  std::string why;
  BlobTrackerOptions o;
  EXPECT_TRUE(o.IsValid(&why));
  o.hue_min = 90;
  o.hue_max = 80;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("hue"), std::string::npos);
  EXPECT_THROW(BlobTracker{o}, std::invalid_argument);
  o = {};
  o.downsample = 0;
  EXPECT_THROW(BlobTracker{o}, std::invalid_argument);
  BlobTracker t;
  EXPECT_THROW(t.track(cv::Mat()), std::invalid_argument);
  EXPECT_THROW(t.track(cv::Mat(48, 64, CV_8UC1, cv::Scalar(0))), std::invalid_argument);
}

// The one-pass threshold gives OpenCV's answer for every 8-bit colour.
TEST(BlobTracker, EveryColourThresholdsAsOpenCvHsv) {
  cv::Mat all(4096, 4096, CV_8UC3);
  for (int i = 0; i < 1 << 24; ++i)
    all.at<cv::Vec3b>(i >> 12, i & 4095) = cv::Vec3b(i & 255, (i >> 8) & 255, i >> 16);
  cv::Mat hsv, mask;
  cv::cvtColor(all, hsv, cv::COLOR_BGR2HSV);
  for (const BlobTrackerOptions& o :
       {BlobTrackerOptions{},
        BlobTrackerOptions{.hue_min = 0, .hue_max = 179, .saturation_min = 1, .value_min = 1}}) {
    cv::inRange(hsv, cv::Scalar(o.hue_min, o.saturation_min, o.value_min),
                cv::Scalar(o.hue_max, 255, 255), mask);
    const BlobTracker t(o);
    int differ = 0, green = 0;
    for (int i = 0; i < 1 << 24; ++i) {
      const bool in = mask.at<std::uint8_t>(i >> 12, i & 4095) != 0;
      green += in;
      differ += in != t.is_green(i & 255, (i >> 8) & 255, i >> 16);
    }
    EXPECT_EQ(differ, 0);
    EXPECT_GT(green, 100000);  // the test sees green colours
  }
}

// The vectorised mask (a division-free prefilter, then the exact test) is
// is_green's answer for every colour, with thresholds at the edges of the
// prefilter's hue cases, at downsampling 1 and 2 (all four sampling phases
// of the all-colour image, so every colour is sampled) and 3.
TEST(BlobTracker, GreenMaskIsIsGreenForEveryColour) {
  cv::Mat all(4096, 4096, CV_8UC3);
  for (int i = 0; i < 1 << 24; ++i)
    all.at<cv::Vec3b>(i >> 12, i & 4095) = cv::Vec3b(i & 255, (i >> 8) & 255, i >> 16);
  using O = BlobTrackerOptions;
  const std::vector<O> options = {
      O{},
      O{.hue_min = 0, .hue_max = 179, .saturation_min = 1, .value_min = 1},
      O{.hue_min = 0, .hue_max = 30, .saturation_min = 0, .value_min = 0},
      O{.hue_min = 150, .hue_max = 179, .saturation_min = 200, .value_min = 30},
      O{.hue_min = 30, .hue_max = 30, .saturation_min = 2, .value_min = 2},
      O{.hue_min = 90, .hue_max = 90, .saturation_min = 255, .value_min = 0},
      O{.hue_min = 89, .hue_max = 151, .saturation_min = 128, .value_min = 255},
      O{.hue_min = 31, .hue_max = 149, .saturation_min = 110, .value_min = 80},
  };
  cv::Mat mask;
  for (std::size_t k = 0; k < options.size(); ++k) {
    const BlobTracker t(options[k]);
    std::vector<std::pair<int, cv::Point>> runs = {{1, {0, 0}}, {3, {0, 0}}};
    if (k < 3) {
      for (const cv::Point phase :
           {cv::Point(0, 0), cv::Point(1, 0), cv::Point(0, 1), cv::Point(1, 1)})
        runs.emplace_back(2, phase);
    }
    for (const auto& [ds, at] : runs) {
      // An odd width leaves a scalar tail on every row.
      const cv::Mat img = all(cv::Rect(at.x, at.y, 4096 - at.x - (ds == 1 ? 3 : 0), 4096 - at.y));
      t.green_mask(img, mask, ds);
      // cv::resize's size: rounded.
      ASSERT_EQ(mask.size(),
                cv::Size(cvRound(img.cols / double(ds)), cvRound(img.rows / double(ds))));
      int differ = 0, green = 0;
      for (int y = 0; y < mask.rows; ++y)
        for (int x = 0; x < mask.cols; ++x) {
          const cv::Vec3b& p =
              img.at<cv::Vec3b>(std::min(y * ds, img.rows - 1), std::min(x * ds, img.cols - 1));
          const bool want = t.is_green(p[0], p[1], p[2]);
          green += want;
          differ += want != (mask.at<std::uint8_t>(y, x) == 255);
        }
      EXPECT_EQ(differ, 0) << "options " << k << ", downsample " << ds << " at " << at;
      if (ds == 1) {
        EXPECT_GT(green, 0) << "options " << k;  // the test sees green colours
      }
    }
  }
}

// What track() computed with OpenCV's resize, cvtColor and inRange before
// the one-pass threshold.
BlobObservation reference_track(const BlobTrackerOptions& o, const cv::Mat& bgr) {
  BlobObservation out;
  out.centre_px = cv::Point2d((bgr.cols - 1) / 2.0, (bgr.rows - 1) / 2.0);
  const int ds = o.downsample;
  const auto threshold = [&](const cv::Mat& img, cv::Mat& mask) {
    cv::Mat hsv;
    cv::cvtColor(img, hsv, cv::COLOR_BGR2HSV);
    cv::inRange(hsv, cv::Scalar(o.hue_min, o.saturation_min, o.value_min),
                cv::Scalar(o.hue_max, 255, 255), mask);
  };
  cv::Mat small = bgr, mask, labels, stats, centroids;
  if (ds > 1) cv::resize(bgr, small, cv::Size(), 1.0 / ds, 1.0 / ds, cv::INTER_NEAREST);
  threshold(small, mask);
  const cv::Mat k3 = cv::getStructuringElement(cv::MORPH_RECT, {3, 3});
  cv::morphologyEx(mask, mask, cv::MORPH_OPEN, k3);
  cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, k3);
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  int best = 0, best_area = 0;
  for (int i = 1; i < n; ++i)
    if (stats.at<int>(i, cv::CC_STAT_AREA) > best_area) {
      best_area = stats.at<int>(i, cv::CC_STAT_AREA);
      best = i;
    }
  if (best == 0) return out;
  const cv::Rect box(stats.at<int>(best, 0), stats.at<int>(best, 1), stats.at<int>(best, 2),
                     stats.at<int>(best, 3));
  const cv::Rect sr =
      (box + cv::Point(-1, -1) + cv::Size(2, 2)) & cv::Rect(0, 0, mask.cols, mask.rows);
  const cv::Rect fr = cv::Rect(sr.x * ds, sr.y * ds, sr.width * ds, sr.height * ds) &
                      cv::Rect(0, 0, bgr.cols, bgr.rows);
  cv::Mat component = labels(sr) == best, blob_mask, roi_mask;
  cv::dilate(component, component, k3);
  if (ds > 1) {
    cv::resize(component, blob_mask, cv::Size(), ds, ds, cv::INTER_NEAREST);
  } else {
    blob_mask = component;
  }
  threshold(bgr(fr), roi_mask);
  roi_mask &= blob_mask(cv::Rect(0, 0, fr.width, fr.height));
  const cv::Moments m = cv::moments(roi_mask, true);
  if (m.m00 <= 0 || m.m00 < o.min_area_px) return out;
  out.seen = true;
  out.area_px = m.m00;
  out.centroid_px = cv::Point2d(fr.x + m.m10 / m.m00, fr.y + m.m01 / m.m00);
  out.bounding_box = cv::boundingRect(roi_mask) + fr.tl();
  return out;
}

// Noisy frames with green ellipses of random size, place and shade (some
// frames with none, some with specks only): the same blob, to the bit, as
// the OpenCV pipeline, at downsampling 1, 2 and 3 and on odd frame sizes.
TEST(BlobTracker, TracksAsTheOpenCvPipeline) {
  cv::RNG rng(7);
  int seen = 0, frames = 0;
  for (int ds : {1, 2, 3}) {
    BlobTrackerOptions o;
    o.downsample = ds;
    BlobTracker tracker(o);
    for (int k = 0; k < 40; ++k) {
      const cv::Size size = k % 4 == 3 ? cv::Size(641, 479) : cv::Size(640, 480);
      cv::Mat img(size, CV_8UC3, cv::Scalar(120, 115, 110));
      const int blobs = k % 5;
      for (int b = 0; b < blobs; ++b) {
        const double shade = rng.uniform(0.3, 1.0);
        const cv::Scalar c(20 * shade, 255 * shade, 57 * shade);
        const int r = b == 0 ? rng.uniform(1, 4) : rng.uniform(2, 60);
        cv::ellipse(img, cv::Point(rng.uniform(0, size.width), rng.uniform(0, size.height)),
                    cv::Size(r, rng.uniform(1, 50)), rng.uniform(0, 180), 0, 360, c, cv::FILLED);
      }
      cv::Mat noise(size, CV_16SC3);
      rng.fill(noise, cv::RNG::NORMAL, 0, 12);
      cv::add(img, noise, img, cv::noArray(), CV_8U);
      const BlobObservation want = reference_track(o, img), got = tracker.track(img);
      ++frames;
      seen += want.seen;
      ASSERT_EQ(got.seen, want.seen) << ds << " " << k;
      EXPECT_EQ(got.area_px, want.area_px) << ds << " " << k;
      EXPECT_EQ(got.centroid_px, want.centroid_px) << ds << " " << k;
      EXPECT_EQ(got.bounding_box, want.bounding_box) << ds << " " << k;
    }
  }
  EXPECT_GT(seen, frames / 2);
  EXPECT_LT(seen, frames);
}

}  // namespace
}  // namespace dock6d::skills::vision
