// The synthetic data is what it claims: the rendered board, detected by
// the real AprilTag detector, gives the projected corners (same ids, same
// order, within a fraction of a pixel) through a distorted camera; the
// sampled views see the whole board; the truth's perturbations have the
// sizes asked for.
#include "calibration/synthetic_dataset.hpp"

#include <gtest/gtest.h>

#include "calibration/camera_model.hpp"
#include "world/model/chain_io.hpp"

namespace dock6d::calibration {
namespace {

// The chain files of the source tree (DOCK6D_SOURCE_DIR, absolute).
std::string data_file(const std::string& name) {
  return std::string(DOCK6D_SOURCE_DIR) + "/world/data/" + name;
}

TEST(SyntheticDataset, RenderedCornersAreTheProjectedOnes) {
  HandEyeScene s = make_hand_eye_scene(2, 4);
  s.camera.distortion = {-0.1, 0.01, 0, 0, 0};
  const BoardRenderer renderer(s.board, s.camera);
  skills::vision::TagDetector detector(calibration_detector_options(s.board), s.camera);
  double sum2 = 0;
  int n = 0;
  for (int i = 0; i < 4; ++i) {
    const BoardView truth = project_board(s.board, s.camera, s.camera_T_board(i), i, true);
    const BoardView in_view = project_board(s.board, s.camera, s.camera_T_board(i), i);
    const auto dets = detector.detect_all(renderer.render(s.camera_T_board(i), 5 + i));
    EXPECT_GE(dets.size(), in_view.tags.size()) << "view " << i;
    EXPECT_GE(in_view.tags.size(), 6u);
    for (const auto& d : dets) {
      const TagCorners* t = nullptr;
      for (const auto& tc : truth.tags)
        if (tc.tag_id == d.id) t = &tc;
      ASSERT_NE(t, nullptr) << "tag " << d.id << " is not on the board";
      for (int c = 0; c < 4; ++c) {
        const double e = (Eigen::Vector2d(d.corners_px[c].x, d.corners_px[c].y) - t->px[c]).norm();
        EXPECT_LT(e, 0.5) << "view " << i << " tag " << d.id << " corner " << c;
        sum2 += e * e;
        ++n;
      }
    }
  }
  EXPECT_LT(std::sqrt(sum2 / n), 0.2);
}

TEST(SyntheticDataset, ChainTruthAndViews) {
  const auto nominal = world::model::load_chain(data_file("arm_2modules.yaml"));
  const ChainTruth t = make_chain_truth(nominal, nominal_camera(), 9);
  EXPECT_NEAR(
      rotation_error_rad(t.chain.camera_in_end_dock, nominal.camera_in_end_dock) * 180 / M_PI, 1.5,
      1e-9);
  EXPECT_NEAR(translation_error_m(t.chain.camera_in_end_dock, nominal.camera_in_end_dock), 3e-3,
              1e-9);
  EXPECT_GT(translation_error_m(t.chain.connections[1], nominal.connections[1]), 0);
  EXPECT_LT(translation_error_m(t.chain.connections[1], nominal.connections[1]), 3e-3);
  EXPECT_NE(t.camera.distortion[0], 0);
  const Board board = make_tag_board();
  const auto q = sample_chain_views(t, board, 5, 3);
  ASSERT_EQ(q.size(), 5u);
  for (const auto& qi : q)
    EXPECT_TRUE(board_in_view(board, t.camera, t.camera_pose(qi).inverse() * t.base_T_board));
  // The same seed gives the same truth.
  const ChainTruth again = make_chain_truth(nominal, nominal_camera(), 9);
  EXPECT_EQ(again.joint_offsets_rad, t.joint_offsets_rad);
}

}  // namespace
}  // namespace dock6d::calibration
