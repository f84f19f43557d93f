// The run video; see video.hpp.
#include "tools/lib/video.hpp"

#include <fmt/format.h>

#include <opencv2/imgproc.hpp>

namespace dock6d::tools {
namespace {

constexpr int kW = 640, kH = 480;

// A camera looking at `target` from `eye`, OpenCV frame (z forward, y down).
Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ());
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitX();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear().col(0) = x;
  p.linear().col(1) = y;
  p.linear().col(2) = z;
  p.translation() = eye;
  return p;
}

}  // namespace

RunVideo::RunVideo(const std::string& path, const world::sim::SimWorld& world, double fps)
    : world_(world), renderer_(world.options().target_module.tag_id), fps_(fps) {
  writer_.open(path, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps, cv::Size(2 * kW, kH));
  outside_.create(kH, kW, CV_8UC3);
  frame_.create(kH, 2 * kW, CV_8UC3);
}

void RunVideo::maybe_add_frame() {
  if (!writer_.isOpened() || world_.now() + 1e-9 < next_s_) return;
  next_s_ += 1.0 / fps_;
  const world::sim::Scene scene = world_.scene();
  const world::TruthSnapshot t = world_.truth();
  // Outside: from above and beside the arm, looking at the target.
  const Eigen::Vector3d target = t.target_body_in_table.translation();
  const double a = t.rig_angle_rad;
  const Eigen::Vector3d eye = target + Eigen::Vector3d(0.9 * std::cos(a + 0.9), 0.9 * std::sin(a + 0.9), 0.55);
  world::sim::PinholeModel k{500, 500, (kW - 1) / 2.0, (kH - 1) / 2.0};
  outside_.setTo(cv::Scalar(40, 40, 40));
  renderer_.render(scene, look_at(eye, target + Eigen::Vector3d(0, 0, 0.15)), k, outside_);
  inside_ = world_.render_camera_ideal();
  if (inside_.size() != cv::Size(kW, kH)) cv::resize(inside_, inside_, cv::Size(kW, kH));
  outside_.copyTo(frame_(cv::Rect(0, 0, kW, kH)));
  inside_.copyTo(frame_(cv::Rect(kW, 0, kW, kH)));
  cv::putText(frame_, fmt::format("t = {:.1f} s  rig {:.1f} deg  wheel {:.1f} rad/s{}", t.time_s, a * 180 / M_PI,
                                  t.wheel_speed_rad_s, t.docked ? "  DOCKED" : ""),
              cv::Point(10, 24), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  cv::putText(frame_, "arm camera", cv::Point(kW + 10, 24), cv::FONT_HERSHEY_SIMPLEX, 0.6,
              cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  writer_.write(frame_);
}

void RunVideo::close() {
  if (writer_.isOpened()) writer_.release();
}

}  // namespace dock6d::tools
