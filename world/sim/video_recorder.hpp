// MP4 of a sim run: an outside view of the rig from a fixed viewpoint beside
// the arm camera's view, with time, rig angle, wheel speed and dock state
// written on it. Easiest path (what `dock6d run --video` does):
//
//   VideoRecorder video("out/run.mp4", *world);
//   while (running) { ...; world->wait(dt); video.capture(*world); }
//
// capture() writes one frame per 1/fps of simulated time that has passed
// (none if less), so the video plays in simulated real time whatever the
// caller's step. The codec: H.264 ('avc1', which browsers play) where the
// OpenCV build can write it, else MPEG-4 Part 2 ('mp4v'); fourcc() says
// which. The constructor throws std::runtime_error if neither opens.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <opencv2/core/mat.hpp>
#include <string>

namespace cv {
class VideoWriter;
}

namespace dock6d::world::sim {

class SimWorld;
class SceneRenderer;

struct VideoOptions {
  double fps = 15;          // frames per simulated second
  int view_width_px = 640;  // each of the two views
  int view_height_px = 480;
  bool camera_view = true;  // the arm camera beside the outside view
};

class VideoRecorder {
 public:
  VideoRecorder(const std::string& path, const SimWorld& world, VideoOptions options = {});
  ~VideoRecorder();
  VideoRecorder(const VideoRecorder&) = delete;
  VideoRecorder& operator=(const VideoRecorder&) = delete;

  // Writes the frames due up to world.now(). `camera_image`, if given, is
  // shown as the arm camera view (e.g. the last frame a skill got, noise
  // and all); otherwise the camera view is rendered ideal from the true pose.
  void capture(const SimWorld& world, const cv::Mat* camera_image = nullptr);
  // A line written under the dock state on the following frames (what
  // `dock6d run --video` shows: the running node).
  void set_caption(std::string caption) { caption_ = std::move(caption); }
  // Finishes the file (also done by the destructor).
  void close();

  const std::string& fourcc() const { return fourcc_; }
  int frames_written() const { return frames_; }
  // The composed frame of the last capture (for tests and thumbnails).
  const cv::Mat& last_frame() const { return last_; }

 private:
  cv::Mat compose(const SimWorld& world, const cv::Mat* camera_image) const;

  VideoOptions options_;
  std::unique_ptr<cv::VideoWriter> writer_;
  std::unique_ptr<SceneRenderer> renderer_;
  std::string fourcc_;
  std::string caption_;
  int start_dof_ = 0;  // the arm's joints at the start: more means aggregated
  double next_time_ = 0;
  int frames_ = 0;
  Eigen::Isometry3d outside_camera_ = Eigen::Isometry3d::Identity();
  cv::Mat last_;
};

}  // namespace dock6d::world::sim
