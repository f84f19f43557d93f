// The board's corners in the dataset's images (see board_detection.hpp).
#include "calibration/board_detection.hpp"

#include <opencv2/imgcodecs.hpp>

#include "calibration/calibration_error.hpp"

namespace dock6d::calibration {

skills::vision::TagDetectorOptions calibration_detector_options(const Board& board) {
  skills::vision::TagDetectorOptions o;
  o.tag_size_m = board.tag_size_m();
  o.expected_tag_id = -1;
  o.refine_photometric = false;
  return o;
}

BoardView detect_board_view(skills::vision::TagDetector& detector, const Board& board,
                            const cv::Mat& image, int pose_index) {
  BoardView view;
  view.pose_index = pose_index;
  for (const auto& det : detector.detect_all(image)) {
    const BoardTag* tag = board.find(det.id);
    if (!tag) continue;
    bool seen = false;  // one detection a tag: detect_all sorts a tag's best first
    for (const auto& t : view.tags) seen = seen || t.tag_id == det.id;
    if (seen) continue;
    TagCorners tc;
    tc.tag_id = det.id;
    for (int c = 0; c < 4; ++c) {
      tc.board_m[c] = tag->corners_m[c];
      tc.px[c] = Eigen::Vector2d(det.corners_px[c].x, det.corners_px[c].y);
    }
    view.tags.push_back(tc);
  }
  return view;
}

BoardObservations detect_board(const Dataset& dataset) {
  skills::vision::TagDetector detector(calibration_detector_options(dataset.board), dataset.camera);
  BoardObservations out;
  for (std::size_t i = 0; i < dataset.poses.size(); ++i) {
    const PoseRecord& rec = dataset.poses[i];
    const cv::Mat image = cv::imread(rec.image_path, cv::IMREAD_GRAYSCALE);
    if (image.empty())
      throw DataError(rec.where + "image '" + rec.image +
                      "' cannot be read, expected an image file (PNG, JPEG, ...)");
    BoardView view = detect_board_view(detector, dataset.board, image, static_cast<int>(i));
    if (view.tags.empty()) {
      out.without_board.push_back(rec.image);
    } else {
      out.views.push_back(std::move(view));
    }
  }
  return out;
}

}  // namespace dock6d::calibration
