// The emulated arm camera as a camera on the network shows it: an MJPEG
// stream over HTTP (multipart/x-mixed-replace, one JPEG a part) on
// 127.0.0.1, which cv::VideoCapture (FFMPEG backend) opens by its URL. One
// thread serves the clients one after the other; `publish()` hands it the
// newest frame and never waits for a client.
#pragma once

#include <asio.hpp>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <opencv2/core/mat.hpp>
#include <string>
#include <thread>
#include <vector>

#include "app/emulator/loopback_server.hpp"

namespace dock6d::tools::emulator {

class MjpegServer {
 public:
  // Listens on 127.0.0.1:port (0: a free port). Throws std::system_error
  // when it cannot.
  explicit MjpegServer(std::uint16_t port, int jpeg_quality = 90);
  ~MjpegServer();
  MjpegServer(const MjpegServer&) = delete;
  MjpegServer& operator=(const MjpegServer&) = delete;

  std::uint16_t port() const { return server_.port(); }
  std::string url() const;  // http://127.0.0.1:PORT/camera.mjpg
  // Encodes and queues the frame (BGR) for the clients.
  void publish(const cv::Mat& bgr);
  std::uint64_t frames_sent() const { return frames_sent_.load(); }

 private:
  void stream_to(asio::ip::tcp::socket& s);
  LoopbackServer server_;
  int quality_;
  std::atomic<std::uint64_t> frames_sent_{0};
  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<std::uint8_t> jpeg_;
  std::uint64_t jpeg_sequence_ = 0;
};

}  // namespace dock6d::tools::emulator
