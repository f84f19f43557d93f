// The camera reader thread; see camera_stream.hpp.
#include "world/hardware/camera_stream.hpp"

#include <chrono>
#include <opencv2/videoio.hpp>

namespace dock6d::world::hardware {
namespace {

cv::VideoCapture& capture(void* p) { return *static_cast<cv::VideoCapture*>(p); }

bool is_device_index(const std::string& s) {
  return !s.empty() && s.size() < 4 && s.find_first_not_of("0123456789") == std::string::npos;
}

}  // namespace

CameraStream::CameraStream(std::string source, std::function<double()> clock)
    : source_(std::move(source)), clock_(std::move(clock)), capture_(new cv::VideoCapture) {}

CameraStream::~CameraStream() {
  stop();
  delete static_cast<cv::VideoCapture*>(capture_);
}

bool CameraStream::start(double timeout_s, std::string* why) {
  cv::VideoCapture& cap = capture(capture_);
  const std::vector<int> params = {
      cv::CAP_PROP_OPEN_TIMEOUT_MSEC, static_cast<int>(timeout_s * 1000),
      cv::CAP_PROP_READ_TIMEOUT_MSEC, static_cast<int>(timeout_s * 1000)};
  const bool opened = is_device_index(source_) ? cap.open(std::stoi(source_), cv::CAP_ANY, params)
                                               : cap.open(source_, cv::CAP_ANY, params);
  if (!opened) {
    if (why) *why = "cannot open the camera " + source_;
    return false;
  }
  stop_.store(false);
  thread_ = std::thread([this] { run(); });
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (frames_read_.load() == 0 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  if (frames_read_.load() == 0) {
    stop();
    if (why) *why = "the camera " + source_ + " gave no frame within the timeout";
    return false;
  }
  return true;
}

void CameraStream::stop() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
  capture(capture_).release();
}

void CameraStream::run() {
  cv::VideoCapture& cap = capture(capture_);
  cv::Mat image;
  int failures = 0;
  while (!stop_.load()) {
    if (!cap.read(image) || image.empty()) {
      // A stream that ended or broke: wait a little, and give up after a
      // second of failures (the robot then sees no frames, as on a dead camera).
      if (++failures > 100) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      continue;
    }
    failures = 0;
    CameraFrame f;
    f.stamp_s = clock_();
    f.image = image.clone();
    {
      std::lock_guard lock(mutex_);
      f.sequence = ++sequence_;
      latest_ = std::move(f);
    }
    frames_read_.fetch_add(1);
  }
}

std::optional<CameraFrame> CameraStream::take_frame() {
  std::lock_guard lock(mutex_);
  auto f = std::move(latest_);
  latest_.reset();
  return f;
}

}  // namespace dock6d::world::hardware
