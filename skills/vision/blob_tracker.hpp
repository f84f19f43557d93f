// The neon-green blob tracker: the coarse search signal of Algorithm 1
// (FLY-SEARCH-DOCK). It thresholds a BGR frame in HSV, cleans the mask
// morphologically, keeps the largest blob and reports its centroid, its area
// and its offset from the image centre. The paper's error E is the offset
// along image x (perpendicular to the bar, the direction the rig turns);
// E is +infinity when nothing is seen.
//
// Easiest path:
//   BlobTracker tracker;                       // defaults suit the marker
//   BlobObservation b = tracker.track(frame.image);
//   if (b.error_px() <= delta_px) { ... centred ... }
//
// Speed: the threshold and the connected components run on an image
// downsampled by `downsample` (nearest neighbour; sampled and thresholded
// in one pass, with OpenCV's HSV arithmetic; a frame with no green pixel
// stops there); only the winning blob is
// then re-thresholded at full resolution inside its bounding box, so the
// centroid and area are full-resolution figures (sub-pixel centroid) while a
// 640x480 frame costs well under a millisecond (tests/bench/vision_bench.cpp).
//
// Pixel convention: OpenCV's. Pixel (i, j) has its centre at (i, j); the
// centre of a W x H image is ((W-1)/2, (H-1)/2).
//
// A BlobTracker keeps scratch buffers: one instance per thread.
#pragma once

#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <string>

namespace dock6d::skills::vision {

// Thresholds use OpenCV's HSV ranges for 8-bit images: hue 0..179 (degrees
// halved), saturation and value 0..255. Neon green (#39FF14) is hue ~56,
// saturation ~235, value 255.
// Which image axis the error E is measured along: the one perpendicular to
// the bar in the image, i.e. the direction the target moves when the rig
// turns (image x for the paper's camera mounting).
enum class ErrorAxis { kImageX, kImageY };

struct BlobTrackerOptions {
  int hue_min = 40;          // lowest hue accepted (OpenCV units, 0..179)
  int hue_max = 85;          // highest hue accepted
  int saturation_min = 110;  // rejects grey and pale green
  int value_min = 80;        // rejects dark pixels (shadowed green is still kept)
  int downsample = 2;        // threshold at 1/downsample resolution (1 = full)
  int open_kernel_px = 3;    // opening (speckle removal) kernel on the downsampled mask; 0 = off
  int close_kernel_px = 3;   // closing (hole filling) kernel on the downsampled mask; 0 = off
  double min_area_px = 30;   // smaller blobs (full-resolution pixels) are noise: "not seen"
  ErrorAxis error_axis = ErrorAxis::kImageX;  // the axis E is measured along

  // True when the options make sense; otherwise false with the reason.
  bool IsValid(std::string* error) const;
};

struct BlobObservation {
  bool seen = false;
  cv::Point2d centroid_px{0, 0};  // full resolution, OpenCV pixel centres
  double area_px = 0;             // full-resolution pixels of the blob
  cv::Rect bounding_box;          // full resolution
  cv::Point2d centre_px{0, 0};    // the centre the offsets are measured from
  // centroid - centre (x right, y down); both 0 when not seen.
  double offset_x_px = 0;
  double offset_y_px = 0;
  ErrorAxis error_axis = ErrorAxis::kImageX;  // from the options

  // The paper's error E: |offset along the error axis| (image x by
  // default), +infinity when not seen.
  double error_px() const {
    return seen ? std::abs(signed_error_px()) : std::numeric_limits<double>::infinity();
  }
  // Signed E (positive: blob right of / below the centre), +infinity when
  // not seen.
  double signed_error_px() const {
    if (!seen) return std::numeric_limits<double>::infinity();
    return error_axis == ErrorAxis::kImageX ? offset_x_px : offset_y_px;
  }
  // The signed image-x offset whatever the error axis, +infinity when not seen.
  double signed_error_x_px() const {
    return seen ? offset_x_px : std::numeric_limits<double>::infinity();
  }
  // Length of the 2D offset, +infinity when not seen.
  double offset_norm_px() const {
    return seen ? std::hypot(offset_x_px, offset_y_px) : std::numeric_limits<double>::infinity();
  }
};

class BlobTracker {
 public:
  // Throws std::invalid_argument when options.IsValid() is false.
  explicit BlobTracker(BlobTrackerOptions options = {});

  // Tracks in a CV_8UC3 BGR image; offsets from the image centre
  // ((W-1)/2, (H-1)/2). Throws std::invalid_argument for another type or an
  // empty image.
  BlobObservation track(const cv::Mat& bgr);
  // Same, with the offsets measured from `centre_px` (e.g. the principal
  // point, or where the end dock's axis meets the image).
  BlobObservation track(const cv::Mat& bgr, cv::Point2d centre_px);

  const BlobTrackerOptions& options() const { return options_; }

  // Whether one 8-bit BGR pixel passes the options' HSV thresholds, with
  // OpenCV's BGR -> HSV conversion: the same answer as cv::inRange on
  // cv::cvtColor(COLOR_BGR2HSV) for every colour.
  bool is_green(int b, int g, int r) const;
  // The green mask (255 / 0, CV_8UC1) of `bgr` sampled every `ds` pixels
  // (nearest neighbour, as cv::resize with INTER_NEAREST picks them): the
  // first step of track(), is_green's answer for every sampled pixel.
  void green_mask(const cv::Mat& bgr, cv::Mat& mask, int ds) const;

 private:
  BlobTrackerOptions options_;
  cv::Mat open_kernel_, close_kernel_;
  // Scratch buffers reused between frames.
  cv::Mat mask_, labels_, stats_, centroids_, roi_mask_, blob_mask_;
};

}  // namespace dock6d::skills::vision
