// Video of a sim run (see video_recorder.hpp).
#include "world/sim/video_recorder.hpp"

#include <fmt/format.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <stdexcept>

#include "world/sim/camera_renderer.hpp"
#include "world/sim/sim_world.hpp"

namespace dock6d::world::sim {
namespace {

// A camera at `eye` looking at `at`, image y pointing down in the world.
Eigen::Isometry3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& at) {
  const Eigen::Vector3d z = (at - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d c = Eigen::Isometry3d::Identity();
  c.linear().col(0) = x;
  c.linear().col(1) = y;
  c.linear().col(2) = z;
  c.translation() = eye;
  return c;
}

}  // namespace

VideoRecorder::VideoRecorder(const std::string& path, const SimWorld& world, VideoOptions options)
    : options_(options),
      writer_(std::make_unique<cv::VideoWriter>()),
      renderer_(std::make_unique<SceneRenderer>(world.options().target_module.tag_id,
                                                board_tag_ids(world.options()))) {
  const auto& o = world.options();
  const double r = o.bar.half_length_m, h = o.pivot.height_m;
  // From outside the orbit, above the table, looking at the pivot's side of
  // the arm: the whole rig and the table around the target are in view.
  outside_camera_ = look_at(Eigen::Vector3d(2.6 * r + 0.4, -2.2 * r - 0.2, 2.2 * h + 0.1),
                            Eigen::Vector3d(0.5 * r, 0, 0.5 * h));
  const int width = options_.view_width_px * (options_.camera_view ? 2 : 1);
  const cv::Size size(width, options_.view_height_px);
  start_dof_ = world.chain().dof();
  for (const char* code : {"avc1", "mp4v"}) {
    if (writer_->open(path, cv::VideoWriter::fourcc(code[0], code[1], code[2], code[3]),
                      options_.fps, size, true)) {
      fourcc_ = code;
      break;
    }
  }
  if (fourcc_.empty())
    throw std::runtime_error(fmt::format("{}: cannot open an MP4 writer (tried avc1, mp4v)", path));
  next_time_ = world.now();
}

VideoRecorder::~VideoRecorder() { close(); }

void VideoRecorder::close() {
  if (writer_ && writer_->isOpened()) writer_->release();
}

cv::Mat VideoRecorder::compose(const SimWorld& world, const cv::Mat* camera_image) const {
  const Scene scene = world.scene();
  cv::Mat outside(options_.view_height_px, options_.view_width_px, CV_8UC3);
  const double f = 0.9 * options_.view_width_px;
  renderer_->render(
      scene, outside_camera_,
      PinholeModel{f, f, 0.5 * (options_.view_width_px - 1), 0.5 * (options_.view_height_px - 1)},
      outside);
  const TruthSnapshot t = world.truth();
  const std::string line1 =
      fmt::format("t {:6.2f} s   rig {:7.2f} deg   wheel {:5.1f} rad/s", t.time_s,
                  t.rig_angle_rad * 180 / M_PI, t.wheel_speed_rad_s);
  const std::string line2 = fmt::format(
      "{}{}{}{}", t.docked ? "DOCKED" : "free", t.target_height_m > 0.005 ? "  LIFTED" : "",
      world.chain().dof() > start_dof_ ? "  AGGREGATED" : "", t.target_toppled ? "  TOPPLED" : "");
  cv::putText(outside, line1, {10, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.55, {255, 255, 255}, 1,
              cv::LINE_AA);
  cv::putText(outside, line2, {10, 44}, cv::FONT_HERSHEY_SIMPLEX, 0.55, {255, 255, 255}, 1,
              cv::LINE_AA);
  if (!caption_.empty())
    cv::putText(outside, caption_, {10, 66}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {255, 255, 255}, 1,
                cv::LINE_AA);
  if (!options_.camera_view) return outside;
  cv::Mat cam =
      camera_image && !camera_image->empty() ? *camera_image : world.render_camera_ideal();
  if (cam.size() != outside.size()) cv::resize(cam, cam, outside.size(), 0, 0, cv::INTER_AREA);
  cv::putText(cam, "arm camera", {10, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.55, {255, 255, 255}, 1,
              cv::LINE_AA);
  cv::Mat both;
  cv::hconcat(outside, cam, both);
  return both;
}

void VideoRecorder::capture(const SimWorld& world, const cv::Mat* camera_image) {
  if (!writer_->isOpened()) return;
  const double now = world.now();
  if (now + 1e-9 < next_time_) return;
  last_ = compose(world, camera_image);
  // Time passed in one go (a long wait) repeats the frame so playback keeps time.
  while (next_time_ <= now + 1e-9) {
    writer_->write(last_);
    ++frames_;
    next_time_ += 1.0 / options_.fps;
  }
}

}  // namespace dock6d::world::sim
