// A chain calibration dataset of the simulated robot as built; see
// sim_calibration_dataset.hpp.
#include "app/sim_calibration_dataset.hpp"

#include <random>
#include <stdexcept>

#include "app/mission_run.hpp"
#include "calibration/dataset.hpp"
#include "calibration/synthetic_dataset.hpp"
#include "world/kinematics/chain_kinematics.hpp"
#include "world/sim/sim_world.hpp"

namespace dock6d::tools {

void write_sim_calibration_dataset(const SimDatasetOptions& o) {
  if (o.views < 1) throw std::runtime_error("sim-dataset: --views must be at least 1");
  world::sim::WorldOptions opt =
      world::sim::load_world_options(o.world.empty() ? default_world_for("") : o.world);
  opt.noise = world::sim::noise_profile(opt, o.noise);
  if (!opt.noise.has_build_errors())
    throw std::runtime_error("sim-dataset: noise profile '" + o.noise +
                             "' has no build errors (the robot is its nominal model)");
  opt.build_seed = o.build_seed;
  const auto world = world::sim::SimWorld::create(opt);
  const world::BuildTruth b = world->build_truth();

  // The robot as built, in the calibration's terms (q_true = q_reported +
  // offset; the sim's encoder reads q_true + its zero offset).
  calibration::ChainTruth truth;
  truth.chain = world->chain();
  truth.chain.camera_in_end_dock = b.camera_in_end_dock;
  for (std::size_t m = 1; m < truth.chain.connections.size() && m < b.connection_errors.size(); ++m)
    truth.chain.connections[m] = truth.chain.connections[m] * b.connection_errors[m];
  truth.joint_offsets_rad = Eigen::VectorXd::Zero(truth.chain.dof());
  for (std::size_t j = 0; j < b.joint_zero_offsets_rad.size(); ++j)
    truth.joint_offsets_rad[static_cast<Eigen::Index>(j)] = -b.joint_zero_offsets_rad[j];
  truth.camera = world->true_camera_intrinsics();

  // The board face up on the table, 0.28 m under the camera of the arm at
  // its true zero (as make_chain_truth places it).
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const world::kinematics::ChainKinematics kin(truth.chain);
  const Eigen::Isometry3d cam0 = kin.camera(Eigen::VectorXd::Zero(truth.chain.dof()));
  truth.base_T_board = Eigen::Isometry3d::Identity();
  truth.base_T_board.linear() =
      Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix() *
      Eigen::AngleAxisd(0.3 * u(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  truth.base_T_board.translation() =
      cam0.translation() + Eigen::Vector3d(0.02 * u(rng), 0.02 * u(rng), -0.28);

  const calibration::Board board = calibration::make_tag_board();
  const auto q = calibration::sample_chain_views(truth, board, o.views, o.seed + 1000);
  const calibration::BoardRenderer renderer(board, truth.camera);
  // camera.yaml: the data sheet (the world file's camera), the solve's start.
  world::CameraIntrinsics nominal = truth.camera;
  const world::sim::PinholeModel k = world::sim::pinhole(opt.camera);
  nominal.fx = k.fx;
  nominal.fy = k.fy;
  nominal.cx = k.cx;
  nominal.cy = k.cy;
  nominal.distortion = opt.camera.distortion;
  if (nominal.distortion.size() != 5) nominal.distortion.assign(5, 0.0);
  calibration::DatasetWriter w(o.out, nominal, board);
  for (int i = 0; i < o.views; ++i)
    w.add_view(renderer.render(
                   truth.camera_pose(q[static_cast<std::size_t>(i)]).inverse() * truth.base_T_board,
                   static_cast<unsigned>(o.seed * 1000 + static_cast<unsigned>(i))),
               q[static_cast<std::size_t>(i)]);
  w.finish();
}

}  // namespace dock6d::tools
