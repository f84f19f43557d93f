// The camera of the sim: draws what a pinhole camera at a pose sees of a
// Scene (table, wedge, modules as shaded boxes, the neon-green marker and the
// tag36h11 texture from apriltag_to_image), then applies the true lens
// distortion and the sensor noise of the noise profile.
//
// Speed: faces are projected and filled with cv::fillConvexPoly (painter's
// order); only the tag texture is warped, by a homography into its bounding
// box, from a mip level near its projected size. Distortion is one cv::remap
// with maps built once.
//
// Pixel convention: OpenCV's (integer coordinates are pixel centres), the
// same as cv::projectPoints. AprilTag reports corners with pixel centres at
// +0.5; subtract 0.5 (or add 0.5 to cx, cy) when relating the two.
#pragma once

#include <cstdint>
#include <opencv2/core/mat.hpp>
#include <random>
#include <vector>

#include "world/sim/scene.hpp"
#include "world/sim/world_options.hpp"

namespace dock6d::world::sim {

// Draws a Scene with an ideal pinhole (no distortion, no noise).
class SceneRenderer {
 public:
  // `board_tag_ids`: the calibration board's tags (Scene::board_tags) it
  // can draw besides the target's tag.
  // `more_target_tag_ids`: the other targets' tags of a several-target
  // world (Scene::more_targets, and Scene::tag_id once another is current).
  explicit SceneRenderer(int tag_id, const std::vector<int>& board_tag_ids = {},
                         const std::vector<int>& more_target_tag_ids = {});
  // `image` must be CV_8UC3 of the wanted size; (cx, cy) may be shifted for
  // a canvas larger than the sensor.
  void render(const Scene& scene, const Eigen::Isometry3d& camera_in_table, const PinholeModel& k,
              cv::Mat& image, double near_m = 0.005) const;
  int tag_texture_cells() const { return cells_; }

 private:
  int tag_id_ = 0;
  int cells_ = 10;                 // tag36h11 with its white border: 10 x 10
  std::vector<cv::Mat> tag_mips_;  // BGR, cells * 2^k pixels square, largest first
  // The board's tags: id and mips (up to 32 px a cell: board tags are seen
  // from farther than the target's).
  std::vector<std::pair<int, std::vector<cv::Mat>>> board_mips_;
  std::vector<std::pair<int, std::vector<cv::Mat>>> target_mips_;  // the other targets' tags
};

// The sensor: renderer + true lens distortion + exposure, blur and pixel
// noise. Random terms come from the generator the caller passes.
class CameraSensor {
 public:
  CameraSensor(const CameraOptions& camera, const NoiseProfile& noise, int tag_id,
               std::uint64_t seed, const std::vector<int>& board_tag_ids = {},
               const std::vector<int>& more_target_tag_ids = {});
  // One exposure of `scene` from its camera pose. `gain` scales brightness.
  cv::Mat capture(const Scene& scene, double gain);
  // Without distortion or noise (tests, video).
  cv::Mat render_ideal(const Scene& scene) const;
  const PinholeModel& pinhole_model() const { return k_; }
  const SceneRenderer& renderer() const { return renderer_; }

 private:
  CameraOptions camera_;
  NoiseProfile noise_;
  PinholeModel k_;
  SceneRenderer renderer_;
  bool distorted_ = false;
  cv::Size canvas_size_;
  PinholeModel canvas_k_;
  cv::Mat map1_, map2_;  // distorted pixel -> canvas pixel
  cv::Mat noise_bank_;   // CV_8SC3 (CV_16SC3 if a value is beyond), twice the frame each way
  std::mt19937_64 rng_;
  cv::Mat canvas_;
  cv::Mat exposure_;  // the last exposure before its blur (profiles with a blur)
};

}  // namespace dock6d::world::sim
