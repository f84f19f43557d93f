// The run video (issue 4): an MP4 that OpenCV can read back, one frame per
// 1/fps of simulated time, outside view beside the arm camera.
#include "world/sim/video_recorder.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>
#include <opencv2/videoio.hpp>

#include "world/sim/sim_world.hpp"

namespace dock6d::world::sim {
namespace {

TEST(VideoRecorder, WritesAnMp4InSimulatedTime) {
  auto world = SimWorld::create(
      load_world_options(std::string(DOCK6D_SOURCE_DIR) + "/missions/worlds/default.yaml"));
  const auto path = (std::filesystem::temp_directory_path() / "dock6d_video_test.mp4").string();
  std::filesystem::remove(path);
  {
    VideoRecorder video(path, *world, VideoOptions{10, 320, 240, true});
    EXPECT_FALSE(video.fourcc().empty());
    std::cout << "[ measured ] video codec: " << video.fourcc() << "\n";
    world->command_wheel_speed(15);
    for (int i = 0; i < 20; ++i) {  // 2 s in 0.1 s steps
      world->wait(0.1);
      video.capture(*world);
    }
    world->wait(0.5);  // a long wait repeats the frame
    video.capture(*world);
    EXPECT_EQ(video.frames_written(), 26);
    EXPECT_EQ(video.last_frame().cols, 640);
    EXPECT_EQ(video.last_frame().rows, 240);
  }
  ASSERT_TRUE(std::filesystem::exists(path));
  EXPECT_GT(std::filesystem::file_size(path), 1000u);
  cv::VideoCapture in(path);
  ASSERT_TRUE(in.isOpened());
  cv::Mat frame;
  int n = 0, width = 0;
  while (in.read(frame)) {
    width = frame.cols;
    ++n;
  }
  EXPECT_EQ(n, 26);
  EXPECT_EQ(width, 640);
}

// H.264 where this OpenCV build can write it (browsers do not play mp4v).
TEST(VideoRecorder, WritesHTwoSixFourWhereTheBuildCan) {
  const auto probe = (std::filesystem::temp_directory_path() / "dock6d_avc1_probe.mp4").string();
  bool can_avc1 = false;
  {
    cv::VideoWriter w;
    can_avc1 = w.open(probe, cv::VideoWriter::fourcc('a', 'v', 'c', '1'), 10, {64, 48}, true);
  }
  std::filesystem::remove(probe);
  auto world = SimWorld::create(
      load_world_options(std::string(DOCK6D_SOURCE_DIR) + "/missions/worlds/default.yaml"));
  const auto path = (std::filesystem::temp_directory_path() / "dock6d_video_codec.mp4").string();
  VideoRecorder video(path, *world, VideoOptions{10, 160, 120, false});
  std::cout << "[ measured ] avc1 available: " << can_avc1 << ", used: " << video.fourcc() << "\n";
  EXPECT_EQ(video.fourcc(), can_avc1 ? "avc1" : "mp4v");
}

// The overlay shows the caption (the running node): the frame differs where it is written.
TEST(VideoRecorder, CaptionIsDrawnOnTheFrame) {
  auto world = SimWorld::create(
      load_world_options(std::string(DOCK6D_SOURCE_DIR) + "/missions/worlds/default.yaml"));
  const auto path = (std::filesystem::temp_directory_path() / "dock6d_video_caption.mp4").string();
  VideoRecorder video(path, *world, VideoOptions{10, 320, 240, false});
  world->wait(0.1);
  video.capture(*world);
  const cv::Mat plain = video.last_frame().clone();
  video.set_caption("/sequence/retry[0]/sequence/search[1]");
  world->wait(0.1);
  video.capture(*world);
  const cv::Rect caption_band(0, 50, 320, 22);
  EXPECT_GT(cv::norm(plain(caption_band), video.last_frame()(caption_band), cv::NORM_L1), 1000.0);
}

}  // namespace
}  // namespace dock6d::world::sim
