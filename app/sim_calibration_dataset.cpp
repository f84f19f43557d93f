// A chain calibration dataset of the simulated robot as built; see
// sim_calibration_dataset.hpp.
#include "app/sim_calibration_dataset.hpp"

#include <random>
#include <stdexcept>

#include "app/evaluator.hpp"
#include "app/mission_run.hpp"
#include "calibration/calibration_file.hpp"
#include "calibration/camera_model.hpp"
#include "calibration/chain_calibration.hpp"
#include "calibration/dataset.hpp"
#include "calibration/synthetic_dataset.hpp"
#include "world/kinematics/chain_kinematics.hpp"
#include "world/sim/sim_world.hpp"

namespace dock6d::tools {

namespace {

// The robot of a build seed in the calibration's terms (q_true =
// q_reported + offset; the sim's encoder reads q_true + its zero offset).
struct BuiltRobot {
  world::sim::WorldOptions options;
  world::BuildTruth build;
  calibration::ChainTruth truth;
};

BuiltRobot built_robot(const SimBuildOptions& o, const char* command) {
  BuiltRobot r;
  r.options = world::sim::load_world_options(o.world.empty() ? default_world_for("") : o.world);
  r.options.noise = world::sim::noise_profile(r.options, o.noise);
  if (!r.options.noise.has_build_errors())
    throw std::runtime_error(std::string(command) + ": noise profile '" + o.noise +
                             "' has no build errors (the robot is its nominal model)");
  r.options.build_seed = o.build_seed;
  const auto world = world::sim::SimWorld::create(r.options);
  r.build = world->build_truth();
  calibration::ChainTruth& truth = r.truth;
  truth.chain = world->chain();
  truth.chain.camera_in_end_dock = r.build.camera_in_end_dock;
  for (std::size_t m = 1;
       m < truth.chain.connections.size() && m < r.build.connection_errors.size(); ++m)
    truth.chain.connections[m] = truth.chain.connections[m] * r.build.connection_errors[m];
  truth.joint_offsets_rad = Eigen::VectorXd::Zero(truth.chain.dof());
  for (std::size_t j = 0; j < r.build.joint_zero_offsets_rad.size(); ++j)
    truth.joint_offsets_rad[static_cast<Eigen::Index>(j)] = -r.build.joint_zero_offsets_rad[j];
  truth.camera = world->true_camera_intrinsics();
  return r;
}

}  // namespace

BuildCheck check_calibration_against_build(const BuildCheckOptions& o) {
  BuiltRobot r = built_robot(o, "calibrate check");
  const world::model::Chain nominal = world::sim::SimWorld::create(r.options)->chain();
  const calibration::CalibrationFile c =
      calibration::read_calibration_file(o.calibration, &nominal);
  if (c.kind != "chain" || !c.ee_T_camera)
    throw std::runtime_error("calibrate check: " + o.calibration + " is not a chain calibration");
  const int dof = nominal.dof();
  BuildCheck out;
  for (int j = 0; j < dof; ++j)
    if (c.joint_offsets_rad[j] == 0) out.held_joints.push_back(j);
  // Gear play: a joint on one side s in every view has its half play in its
  // offset. The sim's link rests on a flank at (1 - 0.05) of the half play
  // (world/sim/sim_step.cpp, kFlankTolerance).
  const double half_play_rad = 0.5 * r.options.noise.backlash_deg * M_PI / 180 * (1 - 0.05);
  if (!o.data.empty() && half_play_rad > 0) {
    const calibration::Dataset d =
        calibration::read_dataset(o.data, calibration::PoseKind::kJoints);
    if (d.gear_play) {
      Eigen::VectorXd lo = Eigen::VectorXd::Constant(dof, 2),
                      hi = Eigen::VectorXd::Constant(dof, -2);
      for (const auto& p : d.poses) {
        const Eigen::VectorXd s = calibration::gear_play_sides(nominal, p.joints_rad, *d.gear_play);
        lo = lo.cwiseMin(s);
        hi = hi.cwiseMax(s);
      }
      for (int j = 0; j < dof; ++j)
        if (lo[j] == hi[j]) r.truth.joint_offsets_rad[j] += lo[j] * half_play_rad;
    }
  }
  const calibration::ChainTruth eq = calibration::fold_held_offsets(r.truth, out.held_joints);
  const Eigen::Isometry3d& mount = eq.chain.camera_in_end_dock;
  constexpr double kDeg = M_PI / 180;
  out.mount_deg = calibration::rotation_error_rad(*c.ee_T_camera, mount) / kDeg;
  out.mount_mm = calibration::translation_error_m(*c.ee_T_camera, mount) * 1e3;
  out.nominal_mount_deg = calibration::rotation_error_rad(nominal.camera_in_end_dock, mount) / kDeg;
  out.nominal_mount_mm = calibration::translation_error_m(nominal.camera_in_end_dock, mount) * 1e3;
  for (int j = 0; j < dof; ++j) {
    const bool held = c.joint_offsets_rad[j] == 0;
    out.offset_deg.push_back(held ? 0.0
                                  : (c.joint_offsets_rad[j] - eq.joint_offsets_rad[j]) / kDeg);
    out.offset_max_deg = std::max(out.offset_max_deg, std::abs(out.offset_deg.back()));
  }
  for (std::size_t m = 1; m < nominal.connections.size() && m < c.connections.size(); ++m) {
    out.connection_max_deg =
        std::max(out.connection_max_deg,
                 calibration::rotation_error_rad(c.connections[m], eq.chain.connections[m]) / kDeg);
    out.connection_max_mm =
        std::max(out.connection_max_mm,
                 calibration::translation_error_m(c.connections[m], eq.chain.connections[m]) * 1e3);
  }
  static_cast<IntrinsicsError&>(out) =
      calibration_error(r.build, nominal, nominal, Eigen::VectorXd::Zero(dof), c.intrinsics, true);
  out.rms_px = c.rms_px;
  return out;
}

void write_sim_calibration_dataset(const SimDatasetOptions& o) {
  if (o.views < 1) throw std::runtime_error("sim-dataset: --views must be at least 1");
  BuiltRobot r = built_robot(o, "sim-dataset");
  const world::sim::WorldOptions& opt = r.options;
  calibration::ChainTruth& truth = r.truth;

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
