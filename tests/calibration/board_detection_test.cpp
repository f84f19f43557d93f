// detect_board_view drops the tags that run off the image: the detector
// fits such a tag's quad to the part of its border in view, and the corner
// at the frame's edge comes out several px off, which the solve would take
// for data (issue 14: 2-8 px in the calibration mission's views, the
// largest model error of the chain solve there). The images are the sim
// camera's (world/sim/camera_renderer.hpp: the board on the table, blur,
// pixel noise, a barrel-distorted lens), as the mission records them.
#include "calibration/board_detection.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "app/mission_run.hpp"
#include "calibration/synthetic_dataset.hpp"
#include "tests/support/dock6d_cli.hpp"
#include "world/sim/camera_renderer.hpp"
#include "world/sim/world_options.hpp"

namespace dock6d::calibration {
namespace {

using Pose = Eigen::Isometry3d;
namespace sim = world::sim;

// The calibration world's board on the table, seen from `height_m` above
// its centre looking down, shifted by `shift_m` (table frame). At 0.25 m
// and 63 mm along x, the image's border cuts the corners of two tags by a
// few px (found by scanning the shift).
struct BoardShot {
  sim::WorldOptions world;
  Board board;
  world::CameraIntrinsics camera;
  Pose camera_T_board = Pose::Identity();
  cv::Mat image;

  BoardShot(const Eigen::Vector2d& shift_m, double height_m,
            std::vector<double> distortion = {-0.08, 0, 0, 0, 0}) {
    world = sim::load_world_options(std::string(DOCK6D_SOURCE_DIR) +
                                    "/missions/worlds/calibration_board.yaml");
    world.noise = sim::noise_profile(world, "hardware_like");
    world.camera.distortion = std::move(distortion);
    board = *tools::calibration_board(world);
    const sim::CalibrationBoardOptions& b = *world.calibration_board;
    const Pose board_in_table = sim::board_in_table(b);
    sim::Scene scene;
    const double hx = 0.5 * (b.columns * b.tag_size_m + (b.columns - 1) * b.gap_m) + b.margin_m;
    const double hy = 0.5 * (b.rows * b.tag_size_m + (b.rows - 1) * b.gap_m) + b.margin_m;
    for (const Eigen::Vector3d& c : {Eigen::Vector3d(-hx, hy, 0), Eigen::Vector3d(hx, hy, 0),
                                     Eigen::Vector3d(hx, -hy, 0), Eigen::Vector3d(-hx, -hy, 0)})
      scene.board_corners.push_back(board_in_table * Eigen::Vector3d(c.x(), c.y(), 0.0001));
    for (int r = 0; r < b.rows; ++r)
      for (int c = 0; c < b.columns; ++c) {
        sim::SceneBoardTag t;
        t.id = b.first_id + r * b.columns + c;
        const Eigen::Vector2d at = b.tag_center_m(r, c);
        t.decal.pose = board_in_table * Eigen::Translation3d(at.x(), at.y(), 0);
        t.decal.size_m = b.tag_size_m;
        scene.board_tags.push_back(t);
      }
    // Looking straight down (camera z along -table z).
    Pose cam = Pose::Identity();
    cam.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
    cam.translation() =
        board_in_table.translation() + Eigen::Vector3d(shift_m.x(), shift_m.y(), height_m);
    scene.camera_in_table = cam;
    sim::CameraSensor sensor(world.camera, world.noise, world.target_module.tag_id, 7,
                             sim::board_tag_ids(world));
    image = sensor.capture(scene, 1.0);
    cv::cvtColor(image, image, cv::COLOR_BGR2GRAY);
    const sim::PinholeModel k = sim::pinhole(world.camera);
    camera = nominal_camera();
    camera.width_px = world.camera.width_px;
    camera.height_px = world.camera.height_px;
    camera.fx = k.fx;
    camera.fy = k.fy;
    camera.cx = k.cx;
    camera.cy = k.cy;
    camera.distortion = world.camera.distortion;
    camera_T_board = cam.inverse() * board_in_table;
  }
};

double worst_corner_error_px(const BoardView& seen, const BoardView& truth) {
  double worst = 0;
  for (const auto& t : seen.tags)
    for (const auto& u : truth.tags)
      if (u.tag_id == t.tag_id)
        for (int c = 0; c < 4; ++c) worst = std::max(worst, (t.px[c] - u.px[c]).norm());
  return worst;
}

TEST(BoardDetection, TagsCutByTheImageBorderAreDropped) {
  const BoardShot s(Eigen::Vector2d(0.063, 0.0), 0.25);
  const BoardView truth = project_board(s.board, s.camera, s.camera_T_board, 0, true);
  skills::vision::TagDetector detector(calibration_detector_options(s.board), s.camera);
  const auto near_border = [&](const Eigen::Vector2d& p) {
    const double m = kImageBorderMarginPx;
    return p.x() < m || p.y() < m || p.x() > s.camera.width_px - 1 - m ||
           p.y() > s.camera.height_px - 1 - m;
  };

  // What the detector gives without the border check: a tag with a corner
  // at (or past) the frame's edge, and that corner far off.
  const BoardView all =
      detect_board_view(detector, s.board, s.image, 0, -std::numeric_limits<double>::infinity());
  int cut = 0;
  for (const auto& t : all.tags)
    for (const auto& p : t.px)
      if (near_border(p)) {
        ++cut;
        break;
      }
  ASSERT_GE(cut, 1) << "the shot must cut a tag by the border";
  EXPECT_GT(worst_corner_error_px(all, truth), 2.0);  // 7.6 px

  // With it (the default): those tags are gone, the rest are kept and right.
  const BoardView kept = detect_board_view(detector, s.board, s.image, 0);
  EXPECT_EQ(kept.tags.size() + static_cast<std::size_t>(cut), all.tags.size());
  EXPECT_GE(kept.tags.size(), 6u);
  for (const auto& t : kept.tags)
    for (const auto& p : t.px) EXPECT_FALSE(near_border(p)) << "tag " << t.tag_id;
  EXPECT_LT(worst_corner_error_px(kept, truth), 0.6);  // 0.4 px: blur and noise
}

// The mean of each corner's error along the ray from the principal point
// (positive: outward), over the corners at least `from_px` from it.
double mean_outward_error_px(const BoardView& seen, const BoardView& truth,
                             const world::CameraIntrinsics& k, double from_px) {
  double sum = 0;
  int n = 0;
  for (const auto& t : seen.tags)
    for (const auto& u : truth.tags)
      if (u.tag_id == t.tag_id)
        for (int c = 0; c < 4; ++c) {
          const Eigen::Vector2d r = u.px[c] - Eigen::Vector2d(k.cx, k.cy);
          if (r.norm() < from_px) continue;
          sum += (t.px[c] - u.px[c]).dot(r.normalized());
          ++n;
        }
  EXPECT_GT(n, 8);
  return sum / std::max(1, n);
}

TEST(BoardDetection, OnTheUndistortedImageTheCornersAreNotPushedOutward) {
  // The board seen off-centre through a barrel lens (k1 -0.12): the tags
  // away from the centre are bent, and the detector's straight-line fit
  // puts their corners outward; found again in the image undistorted with
  // the lens, they are where the lens puts them.
  const BoardShot s(Eigen::Vector2d(0.03, 0.02), 0.30, {-0.12, 0, 0, 0, 0});
  const BoardView truth = project_board(s.board, s.camera, s.camera_T_board, 0, true);
  const std::filesystem::path dir = testing::scratch_path("board_detection", "undistorted");
  std::filesystem::create_directories(dir);
  const std::string image = (dir / "view_000.png").string();
  ASSERT_TRUE(cv::imwrite(image, s.image));
  Dataset d;
  d.board = s.board;
  d.camera = s.camera;
  d.poses.push_back({.image = "view_000.png", .image_path = image});
  const BoardObservations as_seen = detect_board(d);
  const BoardObservations undistorted = detect_board_undistorted(d, s.camera);
  ASSERT_EQ(as_seen.views.size(), 1u);
  ASSERT_EQ(undistorted.views.size(), 1u);
  EXPECT_GE(undistorted.views[0].tags.size(), as_seen.views[0].tags.size() - 1);
  const double before = mean_outward_error_px(as_seen.views[0], truth, s.camera, 200);
  const double after = mean_outward_error_px(undistorted.views[0], truth, s.camera, 200);
  EXPECT_GT(before, 0.1);
  EXPECT_LT(std::abs(after), 0.5 * before);
  EXPECT_LT(worst_corner_error_px(undistorted.views[0], truth), 0.6);
}

}  // namespace
}  // namespace dock6d::calibration
