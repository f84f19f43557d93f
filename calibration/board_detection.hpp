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

// The board's tags that `detector` finds in one image (one detection a
// tag, the detector's best; tags not on the board are ignored).
BoardView detect_board_view(skills::vision::TagDetector& detector, const Board& board,
                            const cv::Mat& image, int pose_index);

// Detects the board in every image of `dataset`. Throws DataError (at the
// image's entry in poses.yaml) for an image that cannot be read. Tags not
// on the board are ignored.
BoardObservations detect_board(const Dataset& dataset);

}  // namespace dock6d::calibration
