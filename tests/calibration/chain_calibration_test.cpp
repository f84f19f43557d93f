// Chain calibration against synthetic truth: 10 seeds of a built arm
// (camera mount off by ~1.5 deg / 3 mm, joint zero offsets sigma 1 deg,
// connection errors 0.5 mm / 0.5 deg per axis, fx, fy +-2 %, cx, cy
// +-8 px, k1 -0.08 +- 0.04), 30 views each, exact corners + 0.3 px noise.
// The parameters the data cannot tell apart must be held and reported;
// the truth is compared in the same parameterisation (fold_held_offsets:
// a held offset folded into what absorbs it, exactly).
#include "calibration/chain_calibration.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <iostream>
#include <random>

#include "calibration/calibration_error.hpp"
#include "calibration/camera_model.hpp"
#include "calibration/synthetic_dataset.hpp"
#include "world/model/chain_io.hpp"

namespace dock6d::calibration {
namespace {

// The chain files of the source tree (DOCK6D_SOURCE_DIR, absolute).
std::string data_file(const std::string& name) {
  return std::string(DOCK6D_SOURCE_DIR) + "/world/data/" + name;
}

constexpr double kDeg = M_PI / 180;

struct ChainCase {
  ChainTruth truth;
  Board board = make_tag_board();
  std::vector<Eigen::VectorXd> q;
  BoardObservations obs;
};

ChainCase make_case(std::uint64_t seed, int views) {
  ChainCase c;
  const auto nominal = world::model::load_chain(data_file("arm_2modules.yaml"));
  c.truth = make_chain_truth(nominal, nominal_camera(), seed);
  c.q = sample_chain_views(c.truth, c.board, views, seed + 1000);
  std::mt19937_64 rng(seed + 2000);
  for (int i = 0; i < views; ++i) {
    const Pose cam_T_board = c.truth.camera_pose(c.q[i]).inverse() * c.truth.base_T_board;
    BoardView v = project_board(c.board, c.truth.camera, cam_T_board, i);
    add_corner_noise(v, 0.3, rng);
    c.obs.views.push_back(v);
  }
  return c;
}

TEST(ChainCalibration, ModelMatchesTheWorldKinematics) {
  // calibrate_chain's own forward kinematics against world/kinematics.
  const auto chain = world::model::load_chain(data_file("arm_2modules.yaml"));
  const world::model::Chain& c = chain;
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::VectorXd q(c.dof());
  for (int i = 0; i < c.dof(); ++i) q[i] = u(rng);
  const Pose a = chain_camera_pose(c, q, Eigen::VectorXd::Zero(c.dof()), {}, {});
  const ChainTruth t{c, Eigen::VectorXd::Zero(c.dof()), nominal_camera(), Pose::Identity()};
  const Pose b = t.camera_pose(q);
  EXPECT_LT(rotation_error_rad(a, b), 1e-12);
  EXPECT_LT(translation_error_m(a, b), 1e-12);
}

TEST(ChainCalibration, RecoversTheChainOverTenSeeds) {
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const ChainCase c = make_case(seed, 30);
    const auto nominal = world::model::load_chain(data_file("arm_2modules.yaml"));
    const ChainCalibrationResult r = calibrate_chain(nominal, c.obs, c.q, nominal_camera());
    ASSERT_TRUE(r.summary.usable) << r.summary.message;
    // Held: the first joint's offset (board), the two beside the connection
    // (connection), the last one's (camera mount), and k3 (options).
    std::vector<int> held_joints;
    for (int j = 0; j < 6; ++j) {
      const auto* p = r.summary.find(fmt::format("joint_offset[{}] ({})", j, r.joint_names[j]));
      ASSERT_NE(p, nullptr);
      if (p->held) held_joints.push_back(j);
    }
    EXPECT_EQ(held_joints, (std::vector<int>{0, 2, 3, 5}));
    EXPECT_TRUE(r.summary.find("k3")->held);
    const ChainTruth eq = fold_held_offsets(c.truth, held_joints);
    std::cout << "seed " << seed << ": mount "
              << rotation_error_rad(r.camera_in_end_dock, eq.chain.camera_in_end_dock) / kDeg
              << " deg "
              << translation_error_m(r.camera_in_end_dock, eq.chain.camera_in_end_dock) * 1e3
              << " mm; conn "
              << rotation_error_rad(r.connections[1], eq.chain.connections[1]) / kDeg << " deg "
              << translation_error_m(r.connections[1], eq.chain.connections[1]) * 1e3
              << " mm; offsets " << (r.joint_offsets_rad[1] - eq.joint_offsets_rad[1]) / kDeg << " "
              << (r.joint_offsets_rad[4] - eq.joint_offsets_rad[4]) / kDeg << " deg; fx sigma "
              << r.summary.find("fx")->sigma << "\n";
    for (int j : {1, 4})
      EXPECT_LT(std::abs(r.joint_offsets_rad[j] - eq.joint_offsets_rad[j]) / kDeg, 0.1)
          << "joint " << j;
    EXPECT_LT(rotation_error_rad(r.camera_in_end_dock, eq.chain.camera_in_end_dock) / kDeg, 0.1);
    EXPECT_LT(translation_error_m(r.camera_in_end_dock, eq.chain.camera_in_end_dock), 0.5e-3);
    EXPECT_LT(rotation_error_rad(r.connections[1], eq.chain.connections[1]) / kDeg, 0.2);
    EXPECT_LT(translation_error_m(r.connections[1], eq.chain.connections[1]), 0.3e-3);
    EXPECT_NEAR(r.intrinsics.fx, c.truth.camera.fx, 0.005 * c.truth.camera.fx);
    EXPECT_NEAR(r.intrinsics.cx, c.truth.camera.cx, 1.5);
    EXPECT_NEAR(r.intrinsics.distortion[0], c.truth.camera.distortion[0], 0.01);
    EXPECT_LT(r.summary.rms_px, 0.5);
    // The sigmas are there and small for what the data determines.
    const auto* s1 = r.summary.find(fmt::format("joint_offset[1] ({})", r.joint_names[1]));
    EXPECT_GT(s1->sigma, 0);
    EXPECT_LT(s1->sigma, 0.05 * kDeg);
    // The calibrated chain's kinematics give the true camera poses.
    const ChainTruth calibrated{r.calibrated_chain, Eigen::VectorXd::Zero(6), r.intrinsics,
                                r.base_T_board};
    for (int i = 0; i < 3; ++i) {
      const Pose a = calibrated.camera_pose(c.q[i]).inverse() * r.base_T_board;
      const Pose b = c.truth.camera_pose(c.q[i]).inverse() * c.truth.base_T_board;
      EXPECT_LT(translation_error_m(a, b), 0.5e-3);
    }
  }
}

TEST(ChainCalibration, TooFewPosesFailWithTheReason) {
  const ChainCase c = make_case(3, 6);
  const auto nominal = world::model::load_chain(data_file("arm_2modules.yaml"));
  try {
    calibrate_chain(nominal, c.obs, c.q, nominal_camera());
    FAIL() << "6 poses accepted";
  } catch (const DegenerateDataError& e) {
    EXPECT_NE(std::string(e.what()).find("too few poses"), std::string::npos) << e.what();
  }
}

TEST(ChainCalibration, FoldedTruthGivesTheSameCameraPoses) {
  const ChainCase c = make_case(4, 3);
  const ChainTruth eq = fold_held_offsets(c.truth, {0, 2, 3, 5});
  for (int i = 0; i < 3; ++i) {
    const Pose a = eq.camera_pose(c.q[i]).inverse() * eq.base_T_board;
    const Pose b = c.truth.camera_pose(c.q[i]).inverse() * c.truth.base_T_board;
    EXPECT_LT(rotation_error_rad(a, b), 1e-12);
    EXPECT_LT(translation_error_m(a, b), 1e-12);
  }
  EXPECT_THROW(fold_held_offsets(c.truth, {1}), std::invalid_argument);
}

TEST(GearPlaySides, AgainstTheLoadTheSideIsTheLoadsWhateverItsSize) {
  // A pose of the calibration mission (build seed 3) where m1.roll's
  // gravity torque is +0.011 N m: below unloaded_torque_nm the fixed
  // approach decides (-1), reached against the load its sign does (+1).
  const auto chain = world::model::load_chain(data_file("arm_2modules.yaml"));
  Eigen::VectorXd q(6);
  q << -0.66375, -0.03864, 1.06269, 0.79886, -0.10821, -1.52633;
  GearPlay play;
  play.unloaded_torque_nm = 0.03;
  play.approach_side = -1;
  const Eigen::VectorXd fixed = gear_play_sides(chain, q, play);
  play.approach_against_load = true;
  const Eigen::VectorXd lifted = gear_play_sides(chain, q, play);
  EXPECT_EQ(fixed[1], -1);
  EXPECT_EQ(lifted[1], +1);
  EXPECT_EQ(fixed[0], lifted[0]);  // loaded far above the threshold: the same either way
  EXPECT_EQ(fixed[2], lifted[2]);
  // No gravity: no load, the approach side everywhere.
  play.gravity_m_s2.setZero();
  EXPECT_EQ(gear_play_sides(chain, q, play), Eigen::VectorXd::Constant(6, -1.0));
}

}  // namespace
}  // namespace dock6d::calibration
