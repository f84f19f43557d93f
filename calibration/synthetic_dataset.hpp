// Synthetic calibration data with known truth, for the tests, the
// benchmark (`dock6d bench calibration`) and rehearsing a calibration
// mission: a tag board, its exact corners through a camera, rendered board
// images, perturbed "true" chains and camera poses that see the board.
// Every random draw comes from the seed given.
//
// Easiest path (a hand-eye dataset folder with known truth):
//   HandEyeScene s = make_hand_eye_scene(seed);
//   BoardRenderer r(s.board, s.camera);
//   DatasetWriter w(dir, s.camera, s.board);
//   for (i...) w.add_view(r.render(s.camera_T_board(i), seed + i), s.base_T_ee[i]);
//   w.finish();
#pragma once

#include <apriltag/apriltag.h>

#include <Eigen/Core>
#include <cmath>
#include <memory>
#include <opencv2/core.hpp>
#include <random>
#include <vector>

#include "calibration/board_detection.hpp"
#include "calibration/dataset.hpp"
#include "world/model/chain.hpp"
#include "world/robot.hpp"

namespace dock6d::calibration {

// A grid of tag36h11 tags, ids from first_id row by row. Board frame:
// origin at the grid's centre, x to the right and y down as printed, z
// into the board (each tag's frame axes, as the detector reports them).
struct TagBoardLayout {
  int columns = 6;
  int rows = 4;
  double tag_size_m = 0.04;  // black-border edge
  double gap_m = 0.015;      // between black borders (>= 2 cells keeps tags apart)
  int first_id = 0;
};
Board make_tag_board(const TagBoardLayout& layout = {});

// 640x480, ~65 deg horizontal field of view, no distortion (DESIGN.md).
world::CameraIntrinsics nominal_camera();

// The board's corners through the camera (cv::projectPoints, with
// distortion), as detection would give them with no noise: the tags in
// view (tag_in_view), or every tag when all_tags.
BoardView project_board(const Board& board, const world::CameraIntrinsics& camera,
                        const Pose& camera_T_board, int pose_index, bool all_tags = false);

// The tag, with its white margin, is in front of the camera at >=
// min_depth_m and inside the image by margin_px.
bool tag_in_view(const BoardTag& tag, const world::CameraIntrinsics& camera,
                 const Pose& camera_T_board, double margin_px = 3, double min_depth_m = 0.08);
void add_corner_noise(BoardView& view, double sigma_px, std::mt19937_64& rng);

// At least min_tags tags in view (tag_in_view) and the board facing the
// camera within max_obliquity_deg: what a usable calibration view needs.
bool board_in_view(const Board& board, const world::CameraIntrinsics& camera,
                   const Pose& camera_T_board, int min_tags = 6, double max_obliquity_deg = 60);

// pose * D(n), n ~ N(0, diag(sigma_rot^2 I, sigma_trans^2 I)) (camera_model.hpp).
Pose perturb_pose(const Pose& pose, double sigma_rot_rad, double sigma_trans_m,
                  std::mt19937_64& rng);

// Renders the board (white, tags as printed, on a grey background) through
// the camera with its distortion: supersampled and area-averaged, then
// Gaussian pixel noise. Holds the camera's distortion map.
class BoardRenderer {
 public:
  struct Options {
    int supersample = 3;
    int background = 110;      // grey level around the board
    int white = 230;           // printed white as seen
    int black = 30;            // printed black as seen
    double noise_sigma = 2.0;  // pixel noise (grey levels)
  };
  BoardRenderer(const Board& board, const world::CameraIntrinsics& camera);
  BoardRenderer(const Board& board, const world::CameraIntrinsics& camera, Options options);
  ~BoardRenderer();
  // CV_8UC1. `noise_seed` seeds the pixel noise.
  cv::Mat render(const Pose& camera_T_board, unsigned noise_seed) const;

 private:
  Board board_;
  world::CameraIntrinsics camera_;
  Options options_;
  apriltag_family_t* family_ = nullptr;
  std::vector<cv::Mat> textures_;  // one per board tag: its 10x10 cells, 8 bit
  cv::Mat map_;                    // distorted pixel -> ideal pixel (CV_32FC2), empty if none
};

// A hand-eye scene with known truth: a fixed board, a camera mount, and
// end-effector poses whose camera sees the board (board_in_view) from
// 0.25-0.45 m, up to 50 deg off the board's normal, turned about the
// optical axis.
struct HandEyeScene {
  world::CameraIntrinsics camera = nominal_camera();
  Board board = make_tag_board();
  Pose ee_T_camera = Pose::Identity();
  Pose base_T_board = Pose::Identity();
  std::vector<Pose> base_T_ee;  // exact
  Pose camera_T_board(int i) const { return (base_T_ee[i] * ee_T_camera).inverse() * base_T_board; }
};
HandEyeScene make_hand_eye_scene(std::uint64_t seed, int views = 25);

// A module chain as built, against its nominal description.
struct ChainTruthOptions {
  double mount_rotation_deg = 1.5;             // camera mount error: this angle about a random axis
  double mount_translation_m = 3e-3;           // ... and this far in a random direction
  double offset_sigma_rad = 1.0 * M_PI / 180;  // joint zero offsets, each
  double connection_sigma_m = 0.5e-3;          // connection errors, per axis
  double connection_sigma_rad = 0.5 * M_PI / 180;
  double focal_fraction = 0.02;  // fx, fy within +-2 % of nominal (uniform)
  double principal_px = 8;       // cx, cy within +-8 px
  double k1_mean = -0.08;        // k1 in k1_mean +- k1_spread (uniform)
  double k1_spread = 0.04;
  double board_distance_m = 0.28;  // board below the hanging arm's camera
};
struct ChainTruth {
  world::model::Chain chain;          // true connections and camera mount
  Eigen::VectorXd joint_offsets_rad;  // q_true = q_reported + offset
  world::CameraIntrinsics camera;     // true intrinsics
  Pose base_T_board = Pose::Identity();
  // The true camera pose for reported angles q (world/kinematics FK).
  Pose camera_pose(const Eigen::VectorXd& q_reported) const;
};
ChainTruth make_chain_truth(const world::model::Chain& nominal,
                            const world::CameraIntrinsics& nominal_camera, std::uint64_t seed,
                            const ChainTruthOptions& options = {});

// Reported joint angles at which the true camera sees the board (board_in_view):
// each joint uniform in +-range_rad about zero, rejected until visible.
// Throws std::runtime_error if `count` are not found in 200000 tries.
std::vector<Eigen::VectorXd> sample_chain_views(const ChainTruth& truth, const Board& board,
                                                int count, std::uint64_t seed,
                                                double range_rad = 1.0);

// The truth in the calibration's parameterisation: each joint offset the
// calibration held (held_joints) folded into what absorbs it (the first
// joint's into the board, the last one's into the camera mount, a joint
// next to a connection into that connection) and set to zero. The camera
// poses of the result equal the truth's for every q. Throws
// std::invalid_argument for a held joint with nothing beside it to absorb it.
ChainTruth fold_held_offsets(const ChainTruth& truth, const std::vector<int>& held_joints);

}  // namespace dock6d::calibration
