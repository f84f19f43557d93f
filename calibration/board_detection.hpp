// Finding the tag board in the dataset's images: the AprilTag detector
// (skills/vision/tag_detector) on each image, each detected corner paired
// with its board-frame point from board.yaml.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "calibration/dataset.hpp"
#include "skills/vision/tag_detector.hpp"

namespace dock6d::calibration {

// One tag seen in one image: the four corners (pixels as seen, OpenCV
// convention, detector order) and their board-frame points.
struct TagCorners {
  int tag_id = 0;
  std::array<Eigen::Vector3d, 4> board_m;
  std::array<Eigen::Vector2d, 4> px;
};

// The board in one image: which pose of the dataset, and its tags.
struct BoardView {
  int pose_index = 0;
  std::vector<TagCorners> tags;
  int corner_count() const { return 4 * static_cast<int>(tags.size()); }
};

struct BoardObservations {
  std::vector<BoardView> views;            // images in which a board tag was found
  std::vector<std::string> without_board;  // images in which none was
};

// The detector settings for calibration: the library's corners without the
// photometric refinement (which would use the very intrinsics being
// estimated).
skills::vision::TagDetectorOptions calibration_detector_options(const Board& board);

// A tag with a corner closer than this to the image's border is dropped:
// the detector fits the quad's lines to the part of the border in view, and
// a corner at (or past) the frame's edge comes out extrapolated, several px
// off (2-8 px in the sim's rendered views with a corner within 4 px of the
// edge, 0.1-0.4 px beyond; docs/results.md, issue 14).
inline constexpr double kImageBorderMarginPx = 5;

// The board's tags that `detector` finds in one image (one detection a
// tag, the detector's best; tags not on the board are ignored, and so are
// tags with a corner within `border_margin_px` of the image's border).
BoardView detect_board_view(skills::vision::TagDetector& detector, const Board& board,
                            const cv::Mat& image, int pose_index,
                            double border_margin_px = kImageBorderMarginPx);

// Detects the board in every image of `dataset`. Throws DataError (at the
// image's entry in poses.yaml) for an image that cannot be read. Tags not
// on the board are ignored.
BoardObservations detect_board(const Dataset& dataset);

// Detects the board again in every image of `dataset` undistorted with
// `intrinsics` (a first solve's estimate), its corners mapped back through
// that distortion into the image as seen. The detector fits straight lines
// to each tag's black border, which a distorted image bends: on a barrel
// lens the corners it finds in the image as seen lie outward of the true
// ones, by more the farther from the centre (0.1 px at 100 px, 0.25-0.35
// px at 300-375 px in the sim's views with k1 about -0.1): a scale error
// the solve reads as focal length and camera distance. In the undistorted
// image the borders are straight. The same border margin as
// detect_board_view, in the image as seen. Without distortion: detect_board.
BoardObservations detect_board_undistorted(const Dataset& dataset,
                                           const world::CameraIntrinsics& intrinsics);

}  // namespace dock6d::calibration
