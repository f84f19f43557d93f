// The arm camera on hardware: cv::VideoCapture from a device index ("0"),
// a file or a stream URL (e.g. the emulator's MJPEG over HTTP), read on its
// own thread so that a slow or stalled source never holds up the control
// loop; the robot takes the newest frame, stamped when it arrived.
#pragma once

#include <atomic>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "world/robot.hpp"

namespace dock6d::world::hardware {

class CameraStream {
 public:
  // `clock` stamps frames (the robot's clock, seconds).
  CameraStream(std::string source, std::function<double()> clock);
  ~CameraStream();
  CameraStream(const CameraStream&) = delete;
  CameraStream& operator=(const CameraStream&) = delete;

  // Opens the source and starts reading; false with why when it cannot be
  // opened or gives no frame within timeout_s.
  bool start(double timeout_s, std::string* why);
  void stop();
  // The newest frame since the last call, or none.
  std::optional<CameraFrame> take_frame();
  std::uint64_t frames_read() const { return frames_read_.load(); }
  // Source time stamp minus arrival (not known for every source): unused here.
  const std::string& source() const { return source_; }

 private:
  void run();
  std::string source_;
  std::function<double()> clock_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> frames_read_{0};
  std::mutex mutex_;
  std::optional<CameraFrame> latest_;
  std::uint64_t sequence_ = 0;
  void* capture_ = nullptr;  // cv::VideoCapture, kept out of the header
};

}  // namespace dock6d::world::hardware
