// OpenCV's pinhole camera for world::CameraIntrinsics, and the pieces that
// draw a tag36h11 into an image of it: what the synthetic images of the
// calibration data (calibration/synthetic_dataset) and of the vision tests
// (tests/support/synthetic_scene.hpp) are both made of.
//
// Pixels follow OpenCV's convention (pixel i's centre at i), as
// cv::projectPoints and cv::undistortPoints have them.
#pragma once

#include <apriltag/apriltag.h>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <vector>

#include "world/robot.hpp"

namespace dock6d::skills::vision {

// The 3x3 camera matrix (CV_64F).
cv::Mat camera_matrix(const world::CameraIntrinsics& k);
// The 1x5 distortion coefficients (k1 k2 p1 p2 k3; 0 where k has none).
cv::Mat distortion_coefficients(const world::CameraIntrinsics& k);

// Points of an object's frame through the camera, with the lens distortion
// or as the ideal pinhole camera sees them.
std::vector<cv::Point2d> project_points(const world::CameraIntrinsics& k,
                                        const Eigen::Isometry3d& camera_T_object,
                                        const std::vector<cv::Point3d>& points,
                                        bool with_distortion);

// For cv::remap: at each pixel of the distorted image, the pixel of the
// ideal image it shows (CV_32FC2, k's size), found by cv::undistortPoints
// iterating to `criteria`. Remapping an ideal image with it applies the lens.
cv::Mat distortion_map(const world::CameraIntrinsics& k, const cv::TermCriteria& criteria);

// The lens applied to an ideal image: `image` remapped through `map`
// (distortion_map), bilinearly, `background` where the ideal image ends.
void apply_distortion(const cv::Mat& map, const cv::Scalar& background, cv::Mat& image);

// Adds Gaussian pixel noise of `sigma` grey levels, from cv::RNG(seed), to
// every channel of an 8-bit image (saturating).
void add_pixel_noise(double sigma, unsigned seed, cv::Mat& image);

// A tag's printed cells (10x10 for tag36h11) in apriltag_to_image's
// orientation, each `white` or `black` (CV_8UC1).
cv::Mat tag_cells(apriltag_family_t* family, int id, int white, int black);

// Draws `cells`, 16 texture pixels a cell, into `image` (grey or BGR) with
// the cells' outer corners as printed (top-left, top-right, bottom-right,
// bottom-left) at `corners_px`, bilinearly; the rest of `image` is left
// as it is.
void draw_cells(const cv::Mat& cells, std::vector<cv::Point2f> corners_px, cv::Mat& image);

}  // namespace dock6d::skills::vision
