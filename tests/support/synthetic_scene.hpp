// Synthetic camera images for the vision tests and benchmark: a tag36h11
// texture (apriltag_to_image) rendered at a known pose by a pinhole camera,
// on a grey background, with neon-green patches, optional lens distortion
// and Gaussian pixel noise.
//
// Geometry, carefully: the texture is total_width = 10 cells wide (a white
// outer border, the black border, 6x6 data bits). The tag "size" that
// estimate_tag_pose wants is the black border's edge, width_at_border = 8
// cells, so a cell is size/8 and the whole texture spans 10 cells centred
// on the tag centre. Tag frame (AprilTag 3's, checked by the tests): origin
// at the centre, x to the right and y down as the texture is printed, z into
// the tag; texture cell-edge coordinate u maps to x = (u - 5) * cell.
//
// Pixels follow OpenCV's convention (pixel i's centre at i). The scene is
// drawn at `supersample` times the resolution and area-averaged down, so
// full-resolution pixel i covers supersampled pixels [S i, S i + S): the
// supersampled coordinate of full-resolution x is (x + 0.5) S - 0.5.
#pragma once

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>

#include <Eigen/Geometry>
#include <array>
#include <cstdlib>
#include <memory>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "skills/vision/pinhole_image.hpp"
#include "world/design_camera.hpp"
#include "world/robot.hpp"

namespace dock6d::test_vision {

// 640x480, 65 deg horizontal field of view (DESIGN.md section 1).
inline world::CameraIntrinsics default_intrinsics() { return world::design_camera(); }

using skills::vision::project_points;

// The black-border corners in AprilTag's detection order: p[0] is tag
// (-s, +s), then (s, s), (s, -s), (-s, -s), with s = size/2.
inline std::array<cv::Point2d, 4> true_corners(const world::CameraIntrinsics& k, double size_m,
                                               const Eigen::Isometry3d& tag_in_camera) {
  const double s = size_m / 2;
  const auto p =
      project_points(k, tag_in_camera, {{-s, s, 0}, {s, s, 0}, {s, -s, 0}, {-s, -s, 0}}, true);
  return {p[0], p[1], p[2], p[3]};
}

struct SceneTag {
  int id = 0;
  double size_m = 0.04;  // black-border edge
  Eigen::Isometry3d tag_in_camera = Eigen::Isometry3d::Identity();
};

struct GreenPatch {
  cv::Rect rect;                // full-resolution pixels, drawn exactly
  cv::Scalar bgr{20, 255, 57};  // neon green #39FF14
};

struct SceneOptions {
  int supersample = 3;
  cv::Scalar background{120, 115, 110};
  int tag_black = 25;      // printed black as seen
  int tag_white = 235;     // printed white as seen
  double noise_sigma = 0;  // Gaussian pixel noise (grey levels)
  unsigned noise_seed = 1;
};

class SceneRenderer {
 public:
  SceneRenderer() : family_(tag36h11_create(), &tag36h11_destroy) {}

  cv::Mat render(const world::CameraIntrinsics& k, const std::vector<SceneTag>& tags,
                 const std::vector<GreenPatch>& patches, const SceneOptions& o = {}) const {
    const int S = o.supersample;
    cv::Mat big(k.height_px * S, k.width_px * S, CV_8UC3, o.background);
    for (const auto& tag : tags) draw_tag(k, tag, o, big);
    cv::Mat img;
    if (S > 1) {
      cv::resize(big, img, cv::Size(k.width_px, k.height_px), 0, 0, cv::INTER_AREA);
    } else {
      img = big;
    }
    // Applies the lens distortion: every output (distorted) pixel looks up
    // where the ideal pinhole camera saw it.
    if (!k.distortion.empty())
      skills::vision::apply_distortion(
          skills::vision::distortion_map(
              k, cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 1e-6)),
          o.background, img);
    for (const auto& p : patches) cv::rectangle(img, p.rect, p.bgr, cv::FILLED);
    if (o.noise_sigma > 0) skills::vision::add_pixel_noise(o.noise_sigma, o.noise_seed, img);
    return img;
  }

 private:
  void draw_tag(const world::CameraIntrinsics& k, const SceneTag& tag, const SceneOptions& o,
                cv::Mat& big) const {
    const cv::Mat cells =
        skills::vision::tag_cells(family_.get(), tag.id, o.tag_white, o.tag_black);
    const int n = cells.cols;  // total_width cells
    const double cell = tag.size_m / family_->width_at_border;
    const double h = n / 2.0 * cell;
    const auto img_pts = project_points(k, tag.tag_in_camera,
                                        {{-h, -h, 0}, {h, -h, 0}, {h, h, 0}, {-h, h, 0}}, false);
    const double S = o.supersample;
    std::vector<cv::Point2f> dst;
    for (const auto& p : img_pts) dst.emplace_back((p.x + 0.5) * S - 0.5, (p.y + 0.5) * S - 0.5);
    skills::vision::draw_cells(cells, dst, big);
  }

  std::unique_ptr<apriltag_family_t, void (*)(apriltag_family_t*)> family_;
};

// A tag pose looking at the tag from `distance_m` along the optical axis
// (offset in the image by x_m, y_m), tilted by tilt_x_rad, tilt_y_rad about
// the tag's own x and y axes, spun by spin_rad about its normal.
inline Eigen::Isometry3d tag_pose(double distance_m, double tilt_x_rad, double tilt_y_rad,
                                  double spin_rad = 0, double x_m = 0, double y_m = 0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x_m, y_m, distance_m);
  T.linear() = (Eigen::AngleAxisd(tilt_x_rad, Eigen::Vector3d::UnitX()) *
                Eigen::AngleAxisd(tilt_y_rad, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(spin_rad, Eigen::Vector3d::UnitZ()))
                   .toRotationMatrix();
  return T;
}

}  // namespace dock6d::test_vision
