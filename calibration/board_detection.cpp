// The board's corners in the dataset's images (see board_detection.hpp).
#include "calibration/board_detection.hpp"

#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "calibration/calibration_error.hpp"
#include "calibration/camera_model.hpp"

namespace dock6d::calibration {

skills::vision::TagDetectorOptions calibration_detector_options(const Board& board) {
  skills::vision::TagDetectorOptions o;
  o.tag_size_m = board.tag_size_m();
  o.expected_tag_id = -1;
  o.refine_photometric = false;
  return o;
}

BoardView detect_board_view(skills::vision::TagDetector& detector, const Board& board,
                            const cv::Mat& image, int pose_index, double border_margin_px) {
  BoardView view;
  view.pose_index = pose_index;
  const double max_u = image.cols - 1 - border_margin_px, max_v = image.rows - 1 - border_margin_px;
  for (const auto& det : detector.detect_all(image)) {
    const BoardTag* tag = board.find(det.id);
    if (!tag) continue;
    bool inside = true;
    for (const auto& c : det.corners_px)
      inside = inside && c.x >= border_margin_px && c.y >= border_margin_px && c.x <= max_u &&
               c.y <= max_v;
    if (!inside) continue;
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

namespace {

cv::Mat read_image(const PoseRecord& rec) {
  cv::Mat image = cv::imread(rec.image_path, cv::IMREAD_GRAYSCALE);
  if (image.empty())
    throw DataError(rec.where + "image '" + rec.image +
                    "' cannot be read, expected an image file (PNG, JPEG, ...)");
  return image;
}

}  // namespace

BoardObservations detect_board_undistorted(const Dataset& dataset,
                                           const world::CameraIntrinsics& k) {
  bool distorted = false;
  for (double d : k.distortion) distorted = distorted || d != 0;
  if (!distorted) return detect_board(dataset);
  // The ideal pinhole image, a quarter of the frame wider on every side
  // (a barrel lens sees more than its pinhole frame).
  world::CameraIntrinsics ideal = k;
  const int pad_x = k.width_px / 4, pad_y = k.height_px / 4;
  ideal.width_px += 2 * pad_x;
  ideal.height_px += 2 * pad_y;
  ideal.cx += pad_x;
  ideal.cy += pad_y;
  ideal.distortion.assign(5, 0.0);
  const cv::Matx33d K(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  const cv::Matx33d K_ideal(ideal.fx, 0, ideal.cx, 0, ideal.fy, ideal.cy, 0, 0, 1);
  cv::Mat map_x, map_y;
  cv::initUndistortRectifyMap(K, k.distortion, cv::noArray(), K_ideal,
                              cv::Size(ideal.width_px, ideal.height_px), CV_32FC1, map_x, map_y);
  const std::array<double, kIntrinsicsSize> block = to_block(k);
  skills::vision::TagDetector detector(calibration_detector_options(dataset.board), ideal);
  const double m = kImageBorderMarginPx;
  BoardObservations out;
  for (std::size_t i = 0; i < dataset.poses.size(); ++i) {
    const PoseRecord& rec = dataset.poses[i];
    const cv::Mat image = read_image(rec);
    cv::Mat undistorted;
    cv::remap(image, undistorted, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT,
              cv::Scalar(128));
    BoardView found = detect_board_view(detector, dataset.board, undistorted, static_cast<int>(i),
                                        -std::numeric_limits<double>::infinity());
    BoardView view;
    view.pose_index = found.pose_index;
    for (TagCorners t : found.tags) {
      bool inside = true;
      for (auto& p : t.px) {
        // Back through the distortion: the corner in the image as seen.
        const Eigen::Vector3d ray((p.x() - ideal.cx) / ideal.fx, (p.y() - ideal.cy) / ideal.fy, 1);
        p = project(block.data(), ray);
        inside = inside && p.x() >= m && p.y() >= m && p.x() <= k.width_px - 1 - m &&
                 p.y() <= k.height_px - 1 - m;
      }
      if (inside) view.tags.push_back(t);
    }
    if (view.tags.empty()) {
      out.without_board.push_back(rec.image);
    } else {
      out.views.push_back(std::move(view));
    }
  }
  return out;
}

BoardObservations detect_board(const Dataset& dataset) {
  skills::vision::TagDetector detector(calibration_detector_options(dataset.board), dataset.camera);
  BoardObservations out;
  for (std::size_t i = 0; i < dataset.poses.size(); ++i) {
    const PoseRecord& rec = dataset.poses[i];
    const cv::Mat image = read_image(rec);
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
