// OpenCV's pinhole camera and the tag drawing of synthetic images; see
// pinhole_image.hpp.
#include "skills/vision/pinhole_image.hpp"

#include <cstdlib>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>

namespace dock6d::skills::vision {

cv::Mat camera_matrix(const world::CameraIntrinsics& k) {
  return (cv::Mat_<double>(3, 3) << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
}

cv::Mat distortion_coefficients(const world::CameraIntrinsics& k) {
  cv::Mat d(1, 5, CV_64F, cv::Scalar(0));
  for (std::size_t i = 0; i < k.distortion.size() && i < 5; ++i)
    d.at<double>(0, int(i)) = k.distortion[i];
  return d;
}

std::vector<cv::Point2d> project_points(const world::CameraIntrinsics& k,
                                        const Eigen::Isometry3d& camera_T_object,
                                        const std::vector<cv::Point3d>& points,
                                        bool with_distortion) {
  cv::Mat r, rvec;
  const Eigen::Matrix3d rot = camera_T_object.linear();
  cv::eigen2cv(rot, r);
  cv::Rodrigues(r, rvec);
  const Eigen::Vector3d t = camera_T_object.translation();
  const cv::Mat tvec = (cv::Mat_<double>(3, 1) << t.x(), t.y(), t.z());
  std::vector<cv::Point2d> out;
  cv::projectPoints(
      points, rvec, tvec, camera_matrix(k),
      with_distortion ? distortion_coefficients(k) : cv::Mat(1, 5, CV_64F, cv::Scalar(0)), out);
  return out;
}

cv::Mat distortion_map(const world::CameraIntrinsics& k, const cv::TermCriteria& criteria) {
  std::vector<cv::Point2f> grid;
  grid.reserve(std::size_t(k.width_px) * k.height_px);
  for (int y = 0; y < k.height_px; ++y)
    for (int x = 0; x < k.width_px; ++x) grid.emplace_back(float(x), float(y));
  std::vector<cv::Point2f> ideal;
  const cv::Mat m = camera_matrix(k);
  cv::undistortPoints(grid, ideal, m, distortion_coefficients(k), cv::noArray(), m, criteria);
  cv::Mat map(k.height_px, k.width_px, CV_32FC2);
  std::copy(ideal.begin(), ideal.end(), map.begin<cv::Point2f>());
  return map;
}

void apply_distortion(const cv::Mat& map, const cv::Scalar& background, cv::Mat& image) {
  cv::Mat out;
  cv::remap(image, out, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, background);
  image = out;
}

void add_pixel_noise(double sigma, unsigned seed, cv::Mat& image) {
  cv::RNG rng(seed);
  cv::Mat noise(image.size(), CV_32FC(image.channels())), f;
  rng.fill(noise, cv::RNG::NORMAL, 0, sigma);
  image.convertTo(f, CV_32F);
  f += noise;
  f.convertTo(image, CV_8U);
}

cv::Mat tag_cells(apriltag_family_t* family, int id, int white, int black) {
  image_u8_t* raw = apriltag_to_image(family, id);
  cv::Mat cells(raw->height, raw->width, CV_8UC1);
  for (int y = 0; y < raw->height; ++y)
    for (int x = 0; x < raw->width; ++x)
      cells.at<uchar>(y, x) = raw->buf[y * raw->stride + x] > 127 ? white : black;
  // image_u8_destroy lives in libapriltag-utils, which is not linked; it is
  // free(buf) then free(image).
  std::free(raw->buf);
  std::free(raw);
  return cells;
}

void draw_cells(const cv::Mat& cells, std::vector<cv::Point2f> corners_px, cv::Mat& image) {
  constexpr int kPixelsPerCell = 16;
  cv::Mat texture;
  cv::resize(cells, texture, cv::Size(cells.cols * kPixelsPerCell, cells.rows * kPixelsPerCell), 0,
             0, cv::INTER_NEAREST);
  if (image.channels() == 3) cv::cvtColor(texture, texture, cv::COLOR_GRAY2BGR);
  const float e = cells.cols * kPixelsPerCell - 0.5f;  // far texture edge, OpenCV pixels
  const std::vector<cv::Point2f> src = {{-0.5f, -0.5f}, {e, -0.5f}, {e, e}, {-0.5f, e}};
  // Warp only into the tag's bounding box (the rest is untouched anyway).
  const cv::Rect roi = (cv::boundingRect(corners_px) + cv::Point(-2, -2) + cv::Size(4, 4)) &
                       cv::Rect(0, 0, image.cols, image.rows);
  if (roi.area() <= 0) return;
  for (auto& d : corners_px) d -= cv::Point2f(float(roi.x), float(roi.y));
  const cv::Mat h = cv::getPerspectiveTransform(src, corners_px);
  cv::Mat target = image(roi);
  cv::warpPerspective(texture, target, h, roi.size(), cv::INTER_LINEAR, cv::BORDER_TRANSPARENT);
}

}  // namespace dock6d::skills::vision
