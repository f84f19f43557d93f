// The MJPEG-over-HTTP server; see mjpeg_server.hpp.
#include "app/emulator/mjpeg_server.hpp"

#include <chrono>
#include <opencv2/imgcodecs.hpp>

namespace dock6d::tools::emulator {
namespace {

constexpr const char* kBoundary = "dock6dframe";

// Reads the request head (up to the blank line) for at most 1 s; false when
// it did not come.
bool read_request(asio::ip::tcp::socket& s) {
  std::string head;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(1);
  s.non_blocking(true);
  while (head.find("\r\n\r\n") == std::string::npos && head.size() < 8192) {
    char buf[1024];
    std::error_code ec;
    const std::size_t n = s.read_some(asio::buffer(buf), ec);
    if (ec == asio::error::would_block) {
      if (std::chrono::steady_clock::now() > deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      continue;
    }
    if (ec) return false;
    head.append(buf, n);
  }
  s.non_blocking(false);
  return head.rfind("GET ", 0) == 0;
}

}  // namespace

MjpegServer::MjpegServer(std::uint16_t port, int jpeg_quality)
    : server_(port), quality_(jpeg_quality) {
  server_.start(
      [this](asio::ip::tcp::socket& s) {
        std::error_code ec;
        s.non_blocking(false);
        s.set_option(asio::ip::tcp::no_delay(true), ec);
        if (read_request(s)) stream_to(s);
      },
      std::chrono::milliseconds(5));
}

MjpegServer::~MjpegServer() {
  server_.request_stop();
  cv_.notify_all();
  server_.stop();
}

std::string MjpegServer::url() const {
  return "http://127.0.0.1:" + std::to_string(server_.port()) + "/camera.mjpg";
}

void MjpegServer::publish(const cv::Mat& bgr) {
  std::vector<std::uint8_t> jpeg;
  cv::imencode(".jpg", bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, quality_});
  {
    std::lock_guard lock(mutex_);
    jpeg_ = std::move(jpeg);
    ++jpeg_sequence_;
  }
  cv_.notify_all();
}

void MjpegServer::stream_to(asio::ip::tcp::socket& s) {
  std::error_code ec;
  const std::string head = std::string("HTTP/1.0 200 OK\r\n") +
                           "Content-Type: multipart/x-mixed-replace; boundary=" + kBoundary +
                           "\r\nCache-Control: no-cache\r\nConnection: close\r\n\r\n";
  asio::write(s, asio::buffer(head), ec);
  std::uint64_t sent = 0;
  while (!ec && !server_.stopping()) {
    std::vector<std::uint8_t> jpeg;
    {
      std::unique_lock lock(mutex_);
      cv_.wait_for(lock, std::chrono::milliseconds(100),
                   [&] { return server_.stopping() || jpeg_sequence_ != sent; });
      if (server_.stopping()) return;
      if (jpeg_sequence_ == sent) continue;
      sent = jpeg_sequence_;
      jpeg = jpeg_;
    }
    const std::string part =
        std::string("--") + kBoundary +
        "\r\nContent-Type: image/jpeg\r\nContent-Length: " + std::to_string(jpeg.size()) +
        "\r\n\r\n";
    const std::vector<asio::const_buffer> bufs = {asio::buffer(part), asio::buffer(jpeg),
                                                  asio::buffer("\r\n", 2)};
    asio::write(s, bufs, ec);
    if (!ec) frames_sent_.fetch_add(1);
  }
}

}  // namespace dock6d::tools::emulator
