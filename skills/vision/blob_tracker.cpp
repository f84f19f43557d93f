// The neon-green blob tracker (see blob_tracker.hpp).
#include "skills/vision/blob_tracker.hpp"

#include <algorithm>
#include <cstdint>
#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <vector>

namespace dock6d::skills::vision {

bool BlobTrackerOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (hue_min < 0 || hue_max > 179 || hue_min > hue_max)
    return fail("hue range must satisfy 0 <= hue_min <= hue_max <= 179 (got " +
                std::to_string(hue_min) + ".." + std::to_string(hue_max) + ")");
  if (saturation_min < 0 || saturation_min > 255)
    return fail("saturation_min must be in 0..255 (got " + std::to_string(saturation_min) + ")");
  if (value_min < 0 || value_min > 255)
    return fail("value_min must be in 0..255 (got " + std::to_string(value_min) + ")");
  if (downsample < 1 || downsample > 8)
    return fail("downsample must be in 1..8 (got " + std::to_string(downsample) + ")");
  if (open_kernel_px < 0 || close_kernel_px < 0)
    return fail("morphology kernel sizes must be >= 0");
  if (!(min_area_px >= 0)) return fail("min_area_px must be >= 0");
  return true;
}

BlobTracker::BlobTracker(BlobTrackerOptions options) : options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument("BlobTrackerOptions: " + why);
  if (options_.open_kernel_px > 0)
    open_kernel_ = cv::getStructuringElement(cv::MORPH_RECT,
                                             {options_.open_kernel_px, options_.open_kernel_px});
  if (options_.close_kernel_px > 0)
    close_kernel_ = cv::getStructuringElement(cv::MORPH_RECT,
                                              {options_.close_kernel_px, options_.close_kernel_px});
}

namespace {

// OpenCV's 8-bit BGR -> HSV (hue 0..179) in integers, as cv::cvtColor
// computes it (color_hsv: 12-bit fixed-point reciprocals of v and of the
// chroma); tests/skills/vision/blob_tracker_test checks every colour against
// cv::cvtColor + cv::inRange.
struct HsvTables {
  static constexpr int kShift = 12;
  int sdiv[256];
  int hdiv[256];
  HsvTables() {
    sdiv[0] = hdiv[0] = 0;
    for (int i = 1; i < 256; ++i) {
      sdiv[i] = cv::saturate_cast<int>((255 << kShift) / (1. * i));
      hdiv[i] = cv::saturate_cast<int>((180 << kShift) / (6. * i));
    }
  }
};

const HsvTables& hsv_tables() {
  static const HsvTables t;
  return t;
}

}  // namespace

namespace {

// The exact test (is_green's arithmetic) with the options unpacked.
inline bool green(int b, int g, int r, const BlobTrackerOptions& o, const HsvTables& t) {
  constexpr int kShift = HsvTables::kShift;
  const int v = std::max(b, std::max(g, r));
  if (v < o.value_min) return false;
  const int diff = v - std::min(b, std::min(g, r));
  const int s = (diff * t.sdiv[v] + (1 << (kShift - 1))) >> kShift;
  if (s < o.saturation_min) return false;
  int h = v == r ? g - b : v == g ? b - r + 2 * diff : r - g + 4 * diff;
  h = (h * t.hdiv[diff] + (1 << (kShift - 1))) >> kShift;
  if (h < 0) h += 180;
  h = std::min(h, 255);  // saturate_cast<uchar>
  return h >= o.hue_min && h <= o.hue_max;
}

#if CV_SIMD128
// A superset of the green pixels, 16 at a time, without divisions: value
// at least value_min; diff * 255 >= (saturation_min - 1) * v (the exact
// saturation, diff * round(255 * 4096 / v) / 4096 rounded, is within 0.6 of
// diff * 255 / v); and a hue range that meets the options' one for the
// channel that is the maximum (red: hue 0..30 or 150..179, green 30..90,
// blue 90..150, each widened by one). The exact test runs on the lanes
// that pass.
struct GreenPrefilter {
  explicit GreenPrefilter(const BlobTrackerOptions& o)
      : value_min(cv::v_setall_u8(static_cast<std::uint8_t>(o.value_min))),
        saturation_min1(
            cv::v_setall_u16(static_cast<std::uint16_t>(std::max(o.saturation_min - 1, 0)))) {
    const auto meets = [&o](int lo, int hi) { return o.hue_min <= hi && o.hue_max >= lo; };
    const auto all = [](bool on) { return cv::v_setall_u8(on ? 0xff : 0); };
    allow_red = all(meets(0, 31) || meets(149, 179));
    allow_green = all(meets(29, 91));
    allow_blue = all(meets(89, 151));
  }
  cv::v_uint8x16 operator()(const cv::v_uint8x16& b, const cv::v_uint8x16& g,
                            const cv::v_uint8x16& r) const {
    const cv::v_uint8x16 v = cv::v_max(b, cv::v_max(g, r));
    const cv::v_uint8x16 diff = v - cv::v_min(b, cv::v_min(g, r));
    cv::v_uint16x8 d0, d1, v0, v1;
    cv::v_expand(diff, d0, d1);
    cv::v_expand(v, v0, v1);
    const cv::v_uint16x8 k255 = cv::v_setall_u16(255);
    const cv::v_uint8x16 sat =
        cv::v_pack(cv::v_mul_wrap(d0, k255) >= cv::v_mul_wrap(saturation_min1, v0),
                   cv::v_mul_wrap(d1, k255) >= cv::v_mul_wrap(saturation_min1, v1));
    const cv::v_uint8x16 is_r = v == r;
    const cv::v_uint8x16 is_g = (v == g) & ~is_r;
    const cv::v_uint8x16 is_b = ~(is_r | is_g);
    const cv::v_uint8x16 hue = (is_r & allow_red) | (is_g & allow_green) | (is_b & allow_blue);
    return (v >= value_min) & sat & hue;
  }
  cv::v_uint8x16 value_min;
  cv::v_uint16x8 saturation_min1;
  cv::v_uint8x16 allow_red, allow_green, allow_blue;
};

// The even bytes of a and then of b.
inline cv::v_uint8x16 even_bytes(const cv::v_uint8x16& a, const cv::v_uint8x16& b) {
  const cv::v_uint16x8 lo = cv::v_setall_u16(0xff);
  return cv::v_pack(cv::v_reinterpret_as_u16(a) & lo, cv::v_reinterpret_as_u16(b) & lo);
}
#endif

}  // namespace

bool BlobTracker::is_green(int b, int g, int r) const {
  return green(b, g, r, options_, hsv_tables());
}

// The mask of cv::inRange(cvtColor(resize(bgr, 1/ds, INTER_NEAREST), HSV))
// in one pass: a coarse pixel is the source pixel (floor(x * ds), floor(y *
// ds)), as cv::resize picks it.
void BlobTracker::green_mask(const cv::Mat& bgr, cv::Mat& mask, int ds) const {
  const HsvTables& t = hsv_tables();
  const double inv = 1.0 / ds, step = 1.0 / inv;
  const cv::Size size(cv::saturate_cast<int>(bgr.cols * inv),
                      cv::saturate_cast<int>(bgr.rows * inv));
  mask.create(size, CV_8UC1);
  // Source column of each coarse column (3 bytes a pixel); whether it is
  // ds * x for all of them (the vector path's assumption).
  std::vector<int> xs(static_cast<std::size_t>(size.width));
  bool regular = true;
  for (int x = 0; x < size.width; ++x) {
    const int sx = std::min(cvFloor(x * step), bgr.cols - 1);
    xs[static_cast<std::size_t>(x)] = 3 * sx;
    regular = regular && sx == ds * x;
  }
#if CV_SIMD128
  const GreenPrefilter prefilter(options_);
  const bool vector = regular && (ds == 1 || ds == 2);
#endif
  for (int y = 0; y < size.height; ++y) {
    const int sy = std::min(cvFloor(y * step), bgr.rows - 1);
    const std::uint8_t* src = bgr.ptr<std::uint8_t>(sy);
    std::uint8_t* out = mask.ptr<std::uint8_t>(y);
    int x = 0;
#if CV_SIMD128
    if (vector) {
      // 16 coarse pixels read 16 * ds source pixels from 3 * ds * x.
      for (; ds * (x + 16) <= bgr.cols && x + 16 <= size.width; x += 16) {
        const std::uint8_t* p = src + 3 * ds * x;
        cv::v_uint8x16 b, g, r;
        if (ds == 1) {
          cv::v_load_deinterleave(p, b, g, r);
        } else {
          cv::v_uint8x16 b0, g0, r0, b1, g1, r1;
          cv::v_load_deinterleave(p, b0, g0, r0);
          cv::v_load_deinterleave(p + 48, b1, g1, r1);
          b = even_bytes(b0, b1);
          g = even_bytes(g0, g1);
          r = even_bytes(r0, r1);
        }
        const cv::v_uint8x16 maybe = prefilter(b, g, r);
        if (!cv::v_check_any(maybe)) {
          cv::v_store(out + x, cv::v_setzero_u8());
          continue;
        }
        alignas(16) std::uint8_t lane[16];
        cv::v_store_aligned(lane, maybe);
        for (int i = 0; i < 16; ++i) {
          const std::uint8_t* q = src + xs[static_cast<std::size_t>(x + i)];
          out[x + i] = lane[i] && green(q[0], q[1], q[2], options_, t) ? 255 : 0;
        }
      }
    }
#endif
    for (; x < size.width; ++x) {
      const std::uint8_t* q = src + xs[static_cast<std::size_t>(x)];
      out[x] = green(q[0], q[1], q[2], options_, t) ? 255 : 0;
    }
  }
}

BlobObservation BlobTracker::track(const cv::Mat& bgr) {
  return track(bgr, cv::Point2d((bgr.cols - 1) / 2.0, (bgr.rows - 1) / 2.0));
}

BlobObservation BlobTracker::track(const cv::Mat& bgr, cv::Point2d centre_px) {
  if (bgr.empty() || bgr.type() != CV_8UC3)
    throw std::invalid_argument("BlobTracker::track: expected a non-empty CV_8UC3 BGR image");
  BlobObservation out;
  out.centre_px = centre_px;
  out.error_axis = options_.error_axis;
  // Frames too small to downsample are thresholded at full resolution.
  const int ds = bgr.cols >= 2 * options_.downsample && bgr.rows >= 2 * options_.downsample
                     ? options_.downsample
                     : 1;

  // 1. Coarse mask: nearest-neighbour downsampling keeps pixel (ds*x, ds*y)
  // (OpenCV computes the source index as floor(x * ds) when the scale
  // factors are given), so a small pixel stands for the ds x ds block at it.
  green_mask(bgr, mask_, ds);
  // Nothing green: no blob (the morphology and the components of an empty
  // mask are empty).
  if (cv::countNonZero(mask_) == 0) return out;
  if (!open_kernel_.empty()) cv::morphologyEx(mask_, mask_, cv::MORPH_OPEN, open_kernel_);
  if (!close_kernel_.empty()) cv::morphologyEx(mask_, mask_, cv::MORPH_CLOSE, close_kernel_);

  // 2. Largest blob.
  const int n = cv::connectedComponentsWithStats(mask_, labels_, stats_, centroids_, 8, CV_32S);
  int best = 0;
  int best_area = 0;
  for (int i = 1; i < n; ++i) {
    const int a = stats_.at<int>(i, cv::CC_STAT_AREA);
    if (a > best_area) {
      best_area = a;
      best = i;
    }
  }
  if (best == 0) return out;

  // 3. Full-resolution refinement inside the blob's box, grown by one coarse
  // pixel so the blob's edges (lost by the opening or between samples) count.
  const cv::Rect small_box(
      stats_.at<int>(best, cv::CC_STAT_LEFT), stats_.at<int>(best, cv::CC_STAT_TOP),
      stats_.at<int>(best, cv::CC_STAT_WIDTH), stats_.at<int>(best, cv::CC_STAT_HEIGHT));
  const cv::Rect sr =
      (small_box + cv::Point(-1, -1) + cv::Size(2, 2)) & cv::Rect(0, 0, mask_.cols, mask_.rows);
  const cv::Rect fr = cv::Rect(sr.x * ds, sr.y * ds, sr.width * ds, sr.height * ds) &
                      cv::Rect(0, 0, bgr.cols, bgr.rows);

  cv::Mat component = labels_(sr) == best;
  cv::dilate(component, component, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
  if (ds > 1) {
    cv::resize(component, blob_mask_, cv::Size(), ds, ds, cv::INTER_NEAREST);
  } else {
    blob_mask_ = component;
  }
  green_mask(bgr(fr), roi_mask_, 1);
  roi_mask_ &= blob_mask_(cv::Rect(0, 0, fr.width, fr.height));

  const cv::Moments m = cv::moments(roi_mask_, /*binaryImage=*/true);
  if (m.m00 <= 0 || m.m00 < options_.min_area_px) return out;
  out.seen = true;
  out.area_px = m.m00;
  out.centroid_px = cv::Point2d(fr.x + m.m10 / m.m00, fr.y + m.m01 / m.m00);
  out.bounding_box = cv::boundingRect(roi_mask_) + fr.tl();
  out.offset_x_px = out.centroid_px.x - centre_px.x;
  out.offset_y_px = out.centroid_px.y - centre_px.y;
  return out;
}

}  // namespace dock6d::skills::vision
