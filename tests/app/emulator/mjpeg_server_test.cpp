// The emulator's camera stream: OpenCV's VideoCapture opens the MJPEG URL
// and decodes the frames that were published, in order, at the size sent
// (the hardware backend's camera path, end to end on loopback).
#include "app/emulator/mjpeg_server.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <thread>

#include "world/hardware/camera_stream.hpp"

namespace dock6d::tools::emulator {
namespace {

cv::Mat frame_with_level(int level) {
  cv::Mat m(480, 640, CV_8UC3, cv::Scalar(level, level, level));
  cv::rectangle(m, {100, 100}, {200, 180}, cv::Scalar(0, 255, 0), cv::FILLED);
  return m;
}

TEST(MjpegServer, VideoCaptureReadsThePublishedFrames) {
  MjpegServer server(0);
  std::atomic<bool> stop{false};
  std::atomic<int> level{10};
  std::thread publisher([&] {
    for (int i = 0; i < 400 && !stop.load(); ++i) {
      server.publish(frame_with_level(level.load()));
      std::this_thread::sleep_for(std::chrono::milliseconds(15));
    }
  });
  cv::VideoCapture cap;
  ASSERT_TRUE(
      cap.open(server.url(), cv::CAP_FFMPEG,
               {cv::CAP_PROP_OPEN_TIMEOUT_MSEC, 3000, cv::CAP_PROP_READ_TIMEOUT_MSEC, 3000}))
      << server.url();
  cv::Mat got;
  ASSERT_TRUE(cap.read(got));
  EXPECT_EQ(got.cols, 640);
  EXPECT_EQ(got.rows, 480);
  EXPECT_NEAR(got.at<cv::Vec3b>(300, 400)[0], 10, 4);
  EXPECT_GT(got.at<cv::Vec3b>(140, 150)[1], 240);  // the green box
  level.store(200);
  bool saw_new = false;
  for (int i = 0; i < 50 && !saw_new; ++i)
    saw_new = cap.read(got) && std::abs(got.at<cv::Vec3b>(300, 400)[0] - 200) < 5;
  EXPECT_TRUE(saw_new);
  cap.release();
  stop.store(true);
  publisher.join();
  EXPECT_GT(server.frames_sent(), 1u);
}

TEST(MjpegServer, TheHardwareCameraStreamTakesNewestFramesStamped) {
  MjpegServer server(0);
  std::atomic<bool> stop{false};
  std::thread publisher([&] {
    for (int i = 0; i < 400 && !stop.load(); ++i) {
      server.publish(frame_with_level(i % 200));
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  const auto t0 = std::chrono::steady_clock::now();
  auto clock = [t0] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  world::hardware::CameraStream cam(server.url(), clock);
  std::string why;
  ASSERT_TRUE(cam.start(3.0, &why)) << why;
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  auto f = cam.take_frame();
  ASSERT_TRUE(f);
  EXPECT_EQ(f->image.cols, 640);
  EXPECT_GT(f->stamp_s, 0);
  EXPECT_LE(f->stamp_s, clock());
  EXPECT_FALSE(cam.take_frame());  // taken: none until the next arrives
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  auto g = cam.take_frame();
  ASSERT_TRUE(g);
  EXPECT_GT(g->sequence, f->sequence);
  cam.stop();
  stop.store(true);
  publisher.join();
}

}  // namespace
}  // namespace dock6d::tools::emulator
