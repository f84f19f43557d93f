// `dock6d run --video`: an MP4 of the run (OpenCV VideoWriter), an outside
// view of the rig beside the arm camera's view, both drawn by the sim's
// scene renderer at 15 fps of simulated time.
#pragma once

#include <memory>
#include <opencv2/videoio.hpp>
#include <string>

#include "world/sim/camera_renderer.hpp"
#include "world/sim/sim_world.hpp"

namespace dock6d::tools {

class RunVideo {
 public:
  RunVideo(const std::string& path, const world::sim::SimWorld& world, double fps = 15);
  // Adds a frame when 1/fps of simulated time has passed since the last one.
  void maybe_add_frame();
  void close();
  bool ok() const { return writer_.isOpened(); }

 private:
  const world::sim::SimWorld& world_;
  world::sim::SceneRenderer renderer_;
  cv::VideoWriter writer_;
  double fps_;
  double next_s_ = 0;
  cv::Mat outside_, inside_, frame_;
};

}  // namespace dock6d::tools
