// Joint offsets, connections, camera mount, board and intrinsics of a
// module chain (see chain_calibration.hpp).
#include "calibration/chain_calibration.hpp"

#include <fmt/format.h>

#include <opencv2/calib3d.hpp>
#include <set>
#include <stdexcept>

#include "calibration/calibration_error.hpp"
#include "calibration/camera_model.hpp"
#include "calibration/hand_eye.hpp"
#include "calibration/intrinsics_calibration.hpp"
#include "calibration/solver_support.hpp"
#include "world/kinematics/chain_kinematics.hpp"

namespace dock6d::calibration {
namespace {

namespace model = world::model;

// The chain's fixed geometry, in the order forward kinematics walks it.
struct ChainGeometry {
  struct Joint {
    Rigid<double> origin;
    Eigen::Vector3d axis;
  };
  struct Module {
    Rigid<double> attach;  // base mount (module 0) or nominal connection
    std::vector<Joint> joints;
    Rigid<double> dock_b;
  };
  std::vector<Module> modules;
  Rigid<double> camera;  // start of the camera mount in the end dock
  int dof = 0;

  ChainGeometry(const model::Chain& chain, const Pose& camera_start) {
    for (std::size_t m = 0; m < chain.modules.size(); ++m) {
      Module mod;
      mod.attach = Rigid<double>::from(m == 0 ? chain.base_mount : chain.connections[m]);
      for (const auto& j : chain.modules[m].joints) {
        mod.joints.push_back({Rigid<double>::from(j.origin), j.axis.normalized()});
        ++dof;
      }
      mod.dock_b = Rigid<double>::from(chain.modules[m].dock_b);
      modules.push_back(mod);
    }
    camera = Rigid<double>::from(camera_start);
  }

  template <typename T>
  static Rigid<T> cast(const Rigid<double>& r) {
    Rigid<T> o;
    o.r = r.r.cast<T>();
    o.t = r.t.cast<T>();
    return o;
  }

  // End dock in the arm base: q (double), offsets, connection deltas.
  template <typename T>
  Rigid<T> end_dock(const Eigen::VectorXd& q, const T* offsets, const T* conn) const {
    Rigid<T> t;
    int k = 0;
    for (std::size_t m = 0; m < modules.size(); ++m) {
      t = t * cast<T>(modules[m].attach);
      if (m > 0) t = t * pose_delta(conn + 6 * (m - 1));
      for (const auto& j : modules[m].joints) {
        t = t * cast<T>(j.origin);
        t.r = t.r * axis_rotation(j.axis, T(q[k]) + offsets[k]);
        ++k;
      }
      t = t * cast<T>(modules[m].dock_b);
    }
    return t;
  }

  template <typename T>
  Rigid<T> camera_pose(const Eigen::VectorXd& q, const T* offsets, const T* conn,
                       const T* dcam) const {
    return end_dock(q, offsets, conn) * cast<T>(camera) * pose_delta(dcam);
  }
};

// One tag's corners in one view. Parameter blocks: offsets (dof),
// [connection deltas (6 (modules-1))], camera delta (6), board delta (6),
// intrinsics (9), [the view's base angle about the pivot (1)].
struct TagCost {
  const ChainGeometry* geometry;
  Eigen::VectorXd q;
  TagReprojection corners;
  bool has_connections;
  std::optional<BasePivot> pivot;
  Eigen::VectorXd sides;  // with gear play: the view's side of each joint's play

  template <typename T>
  bool operator()(T const* const* p, T* r) const {
    int b = 0;
    const T* offsets = p[b++];
    const T* conn = has_connections ? p[b++] : nullptr;
    const T* dcam = p[b++];
    const T* db = p[b++];
    const T* k = p[b++];
    const T* angle = pivot ? p[b++] : nullptr;
    std::vector<T> eff;
    if (sides.size() > 0) {
      // The link angles: the offset and the side of the gear play.
      const T* play = p[b++];
      for (int j = 0; j < sides.size(); ++j) eff.push_back(offsets[j] + T(sides[j]) * play[j]);
      offsets = eff.data();
    }
    Rigid<T> base_T_cam = geometry->camera_pose(q, offsets, conn, dcam);
    if (pivot) {
      // The view's base, turned by its angle about the pivot axis.
      Rigid<T> turn;
      turn.r = axis_rotation(pivot->axis, angle[0]);
      const Eigen::Matrix<T, 3, 1> at = pivot->point_m.cast<T>();
      turn.t = at - turn.r * at;
      base_T_cam = turn * base_T_cam;
    }
    corners.residuals(base_T_cam, db, k, r);
    return true;
  }
};

// A zero-mean Gaussian prior on each element of a block: x / sigma.
class DiagonalPrior : public ceres::CostFunction {
 public:
  explicit DiagonalPrior(std::vector<double> sigma) : inv_(sigma) {
    for (auto& v : inv_) v = 1.0 / v;
    set_num_residuals(static_cast<int>(inv_.size()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(inv_.size()));
  }
  bool Evaluate(double const* const* p, double* r, double** j) const override {
    const int n = static_cast<int>(inv_.size());
    for (int i = 0; i < n; ++i) r[i] = p[0][i] * inv_[i];
    if (j && j[0]) {
      std::fill(j[0], j[0] + n * n, 0.0);
      for (int i = 0; i < n; ++i) j[0][i * n + i] = inv_[i];
    }
    return true;
  }

 private:
  std::vector<double> inv_;
};

}  // namespace

std::vector<Eigen::VectorXd> joint_angles(const Dataset& dataset) {
  std::vector<Eigen::VectorXd> out;
  for (const auto& p : dataset.poses) out.push_back(p.joints_rad);
  return out;
}

Eigen::VectorXd gear_play_sides(const model::Chain& chain, const Eigen::VectorXd& q,
                                const GearPlay& play) {
  const world::kinematics::ChainKinematics kin(chain);
  Eigen::VectorXd sides = Eigen::VectorXd::Constant(kin.dof(), play.approach_side);
  // Each link's mass and centre of mass (arm-base frame), in chain order,
  // with the index of the first joint that moves it.
  struct Mass {
    double kg;
    Eigen::Vector3d com;
    int moved_by;  // joints below this index move it
  };
  std::vector<Mass> masses;
  for (int m = 0; m < static_cast<int>(chain.modules.size()); ++m) {
    const auto& mod = chain.modules[static_cast<std::size_t>(m)];
    for (int l = 0; l < static_cast<int>(mod.links.size()); ++l) {
      const auto& link = mod.links[static_cast<std::size_t>(l)];
      const Pose f = kin.frame(q, kin.link_ref(m, l));
      // links[l] moves with joints[l-1] of its module (links[0] with the joint before the module).
      masses.push_back({link.mass_kg, f * link.com, kin.module_first_joint(m) + l});
    }
  }
  int k = 0;
  for (int m = 0; m < static_cast<int>(chain.modules.size()); ++m)
    for (const auto& js : chain.modules[static_cast<std::size_t>(m)].joints) {
      const Pose jf = kin.frame(q, kin.joint_ref(k));
      const Eigen::Vector3d axis = jf.linear() * js.axis.normalized();
      double torque = 0;
      for (const Mass& ms : masses)
        if (ms.moved_by > k)
          torque += (ms.com - jf.translation()).cross(ms.kg * play.gravity_m_s2).dot(axis);
      const double unloaded = play.approach_against_load ? 0.0 : play.unloaded_torque_nm;
      if (std::abs(torque) > unloaded) sides[k] = torque > 0 ? 1 : -1;
      ++k;
    }
  return sides;
}

Pose chain_camera_pose(const model::Chain& chain, const Eigen::VectorXd& q,
                       const Eigen::VectorXd& offsets_rad,
                       const std::vector<double>& connection_deltas,
                       const std::array<double, 6>& camera_delta) {
  const ChainGeometry g(chain, chain.camera_in_end_dock);
  std::vector<double> conn = connection_deltas;
  conn.resize(6 * std::max<std::size_t>(1, chain.modules.size()), 0.0);
  const Rigid<double> c = g.camera_pose(q, offsets_rad.data(), conn.data(), camera_delta.data());
  Pose out = Pose::Identity();
  out.linear() = c.r;
  out.translation() = c.t;
  return out;
}

ChainCalibrationResult calibrate_chain(const model::Chain& chain, const BoardObservations& obs,
                                       const std::vector<Eigen::VectorXd>& joints_rad,
                                       const world::CameraIntrinsics& initial,
                                       const ChainCalibrationOptions& o) {
  std::string why;
  if (!chain.is_valid(&why)) throw std::invalid_argument("calibrate_chain: " + why);
  if (chain.camera_module_index() != static_cast<int>(chain.modules.size()) - 1)
    throw std::invalid_argument("calibrate_chain: the camera is not on the last module");
  const int dof = chain.dof();
  const int modules = static_cast<int>(chain.modules.size());
  for (const auto& v : obs.views)
    if (joints_rad.at(v.pose_index).size() != dof)
      throw std::invalid_argument(
          fmt::format("calibrate_chain: pose {} has {} joint angles, the "
                      "chain has {} joints",
                      v.pose_index, joints_rad[v.pose_index].size(), dof));
  const int n = static_cast<int>(obs.views.size());

  // The nominal end-dock poses and PnP board poses: rotation check and the
  // closed-form start.
  const ChainGeometry nominal(chain, chain.camera_in_end_dock);
  std::vector<Pose> ee, cam_T_board;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(dof);
  std::vector<double> zero_conn(6 * std::max(1, modules - 1), 0.0);
  for (const auto& v : obs.views) {
    const Rigid<double> e =
        nominal.end_dock(joints_rad[v.pose_index], zero.data(), zero_conn.data());
    Pose p = Pose::Identity();
    p.linear() = e.r;
    p.translation() = e.t;
    ee.push_back(p);
    cam_T_board.push_back(board_pose_pnp(v, initial));
  }
  if (n >= 3) {
    const double spread = rotation_spread_deg(ee);
    if (spread < o.min_rotation_spread_deg)
      throw_too_little_rotation("chain calibration", "end dock", spread, o.min_rotation_spread_deg);
  }
  if (n < std::max(3, o.min_views))
    throw_too_few_views("poses", "chain calibration", n, obs.without_board.size(),
                        std::max(3, o.min_views));
  const Pose x0 = opencv_hand_eye(ee, cam_T_board, cv::CALIB_HAND_EYE_PARK);
  std::vector<Pose> boards;
  for (int i = 0; i < n; ++i) boards.push_back(ee[i] * x0 * cam_T_board[i]);
  const Pose b0 = mean_pose(boards);
  const ChainGeometry geometry(chain, x0);

  // Parameter blocks.
  Eigen::VectorXd offsets = Eigen::VectorXd::Zero(dof);
  std::vector<double> conn(6 * std::max(1, modules - 1), 0.0);
  std::array<double, 6> dcam{}, db{};
  std::array<double, kIntrinsicsSize> k = to_block(initial);
  const bool has_conn = modules > 1;
  std::optional<BasePivot> pivot = o.base_pivot;
  if (pivot) {
    if (!(pivot->axis.norm() > 0))
      throw std::invalid_argument("calibrate_chain: the base pivot's axis is zero");
    pivot->axis.normalize();
  }
  std::vector<double> angles(pivot ? static_cast<std::size_t>(n) : 0, 0.0);
  Eigen::VectorXd play = Eigen::VectorXd::Zero(dof);
  std::vector<Eigen::VectorXd> sides(static_cast<std::size_t>(n));
  if (o.gear_play)
    for (int i = 0; i < n; ++i)
      sides[static_cast<std::size_t>(i)] =
          gear_play_sides(chain, joints_rad[obs.views[i].pose_index], *o.gear_play);

  ceres::Problem problem;
  std::vector<ceres::ResidualBlockId> reproj;
  int corners = 0;
  for (int i = 0; i < n; ++i)
    for (const auto& t : obs.views[i].tags) {
      auto* cost = new ceres::DynamicAutoDiffCostFunction<TagCost, 8>(
          new TagCost{&geometry,
                      joints_rad[obs.views[i].pose_index],
                      {b0, t.board_m, t.px, 1.0 / o.corner_sigma_px},
                      has_conn,
                      pivot,
                      sides[static_cast<std::size_t>(i)]});
      std::vector<double*> blocks = {offsets.data()};
      cost->AddParameterBlock(dof);
      if (has_conn) {
        cost->AddParameterBlock(static_cast<int>(conn.size()));
        blocks.push_back(conn.data());
      }
      for (double* b : {dcam.data(), db.data()}) {
        cost->AddParameterBlock(6);
        blocks.push_back(b);
      }
      cost->AddParameterBlock(kIntrinsicsSize);
      blocks.push_back(k.data());
      if (pivot) {
        cost->AddParameterBlock(1);
        blocks.push_back(&angles[static_cast<std::size_t>(i)]);
      }
      if (o.gear_play) {
        cost->AddParameterBlock(dof);
        blocks.push_back(play.data());
      }
      cost->SetNumResiduals(8);
      reproj.push_back(problem.AddResidualBlock(
          cost, new ceres::HuberLoss(2 * o.huber_px / o.corner_sigma_px), blocks));
      corners += 4;
    }

  // Scalars in keep-first order.
  std::vector<ScalarRef> scalars;
  add_intrinsics_scalars(scalars, k.data());
  add_pose_scalars(scalars, db.data(), "base_T_board", 0.01, 0.001);
  add_pose_scalars(scalars, dcam.data(), "camera_in_end_dock", 0.01, 0.001);
  for (int m = 1; m < modules; ++m)
    add_pose_scalars(scalars, conn.data() + 6 * (m - 1), fmt::format("connection[{}]", m), 0.01,
                     0.001);
  ChainCalibrationResult out;
  for (int m = 0; m < modules; ++m)
    for (const auto& j : chain.modules[m].joints) {
      const std::string module_name =
          chain.modules[m].name.empty() ? fmt::format("m{}", m + 1) : chain.modules[m].name;
      out.joint_names.push_back(module_name + "." + j.name);
    }
  for (int j = 0; j < dof; ++j)
    scalars.push_back({offsets.data(), dof, j,
                       fmt::format("joint_offset[{}] ({})", j, out.joint_names[j]), "rad", 0.01});
  for (std::size_t i = 0; i < angles.size(); ++i)
    scalars.push_back({&angles[i], 1, 0, fmt::format("base_angle[{}]", i), "rad", 0.01});
  if (o.gear_play)
    for (int j = 0; j < dof; ++j)
      scalars.push_back({play.data(), dof, j,
                         fmt::format("gear_play[{}] ({})", j, out.joint_names[j]), "rad", 0.01});
  // The connection blocks are one block of 6 (modules - 1): fix block sizes.
  for (auto& s : scalars)
    if (s.block >= conn.data() && s.block < conn.data() + conn.size()) {
      s.index += static_cast<int>(s.block - conn.data());
      s.block = conn.data();
      s.block_size = static_cast<int>(conn.size());
    }

  SolveSummary& s = out.summary;
  std::set<int> held;
  for (int i = 0; i < kIntrinsicsSize; ++i) {
    const char* why = !o.refine_intrinsics                             ? "refine_intrinsics false"
                      : (i == 8 && !o.estimate_k3)                     ? "estimate_k3 false"
                      : ((i == 6 || i == 7) && !o.estimate_tangential) ? "estimate_tangential false"
                                                                       : nullptr;
    if (!why) continue;
    held.insert(i);
    s.held.push_back(scalars[i].name + ": held by the options (" + why + ")");
  }
  {
    std::vector<ScalarRef> candidates;
    std::vector<int> index;
    for (int i = 0; i < static_cast<int>(scalars.size()); ++i)
      if (!held.count(i)) {
        candidates.push_back(scalars[i]);
        index.push_back(i);
      }
    for (int d : dependent_scalars(problem, candidates, reproj, o.identifiability_tolerance)) {
      held.insert(index[d]);
      s.held.push_back(scalars[index[d]].name +
                       ": the data cannot tell it apart from the parameters before it (intrinsics, "
                       "board, camera mount, connections, joint offsets, base angles, gear play "
                       "in this order)");
    }
  }
  const int free_params = static_cast<int>(scalars.size() - held.size());
  const int needed = std::max(std::max(3, o.min_views), (free_params + 5) / 6 + 1);
  if (n < needed)
    throw DegenerateDataError(fmt::format(
        "too few poses for the chain calibration: {} view(s) with the board, the {} free "
        "parameters need at least {}",
        n, free_params, needed));

  // Priors on the offsets and the connection corrections.
  problem.AddResidualBlock(new DiagonalPrior(std::vector<double>(dof, o.offset_prior_sigma_rad)),
                           nullptr, offsets.data());
  if (has_conn) {
    std::vector<double> sig;
    for (int m = 1; m < modules; ++m)
      for (int i = 0; i < 6; ++i)
        sig.push_back(i < 3 ? o.connection_prior_sigma_rad : o.connection_prior_sigma_m);
    problem.AddResidualBlock(new DiagonalPrior(sig), nullptr, conn.data());
  }
  for (auto& a : angles)
    problem.AddResidualBlock(new DiagonalPrior({o.base_angle_prior_sigma_rad}), nullptr, &a);
  if (o.gear_play)
    problem.AddResidualBlock(
        new DiagonalPrior(std::vector<double>(dof, o.gear_play_prior_sigma_rad)), nullptr,
        play.data());
  s.views = n;
  s.corners = corners;
  s.skipped_images = obs.without_board;
  hold_solve_and_summarise(problem, scalars, held, reproj, o.corner_sigma_px, o.max_iterations, s);

  out.joint_offsets_rad = offsets;
  out.gear_play_rad = play;
  out.base_angles_rad =
      Eigen::Map<const Eigen::VectorXd>(angles.data(), static_cast<Eigen::Index>(angles.size()));
  out.connections.assign(modules, Pose::Identity());
  for (int m = 1; m < modules; ++m)
    out.connections[m] = apply_delta(chain.connections[m], conn.data() + 6 * (m - 1));
  out.camera_in_end_dock = apply_delta(x0, dcam.data());
  out.base_T_board = apply_delta(b0, db.data());
  out.intrinsics = from_block(k.data(), initial.width_px, initial.height_px);
  out.calibrated_chain = chain;
  out.calibrated_chain.camera_in_end_dock = out.camera_in_end_dock;
  int j = 0;
  for (int m = 0; m < modules; ++m) {
    if (m > 0) out.calibrated_chain.connections[m] = out.connections[m];
    for (auto& js : out.calibrated_chain.modules[m].joints) {
      js.origin = js.origin * Eigen::AngleAxisd(offsets[j++], js.axis.normalized());
      // The limits are in reported angles; the turned origin keeps them there.
    }
  }
  return out;
}

}  // namespace dock6d::calibration
