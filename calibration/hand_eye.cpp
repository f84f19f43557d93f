// Eye-in-hand calibration (see hand_eye.hpp).
#include "calibration/hand_eye.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <set>

#include "calibration/calibration_error.hpp"
#include "calibration/camera_model.hpp"
#include "calibration/intrinsics_calibration.hpp"
#include "calibration/solver_support.hpp"

namespace dock6d::calibration {
namespace {

// One tag's corners: camera_T_board = (E D(de) X0 D(dx))^-1 B0 D(db).
struct TagCost {
  Pose base_T_ee, x0;
  TagReprojection corners;

  template <typename T>
  bool operator()(const T* de, const T* dx, const T* db, const T* k, T* r) const {
    const Rigid<T> base_T_cam =
        Rigid<T>::from(base_T_ee) * pose_delta(de) * Rigid<T>::from(x0) * pose_delta(dx);
    corners.residuals(base_T_cam, db, k, r);
    return true;
  }
};

// The prior of one pose correction: delta / sigma.
struct PosePrior {
  double inv_rot, inv_trans;
  template <typename T>
  bool operator()(const T* d, T* r) const {
    for (int i = 0; i < 3; ++i) r[i] = d[i] * T(inv_rot);
    for (int i = 3; i < 6; ++i) r[i] = d[i] * T(inv_trans);
    return true;
  }
};

void to_cv(const Pose& p, cv::Mat& r, cv::Mat& t) {
  const Eigen::Matrix3d rot = p.linear();
  const Eigen::Vector3d tr = p.translation();
  cv::eigen2cv(rot, r);
  cv::eigen2cv(tr, t);
}

}  // namespace

std::vector<Pose> end_effector_poses(const Dataset& dataset) {
  std::vector<Pose> out;
  for (const auto& p : dataset.poses) out.push_back(p.base_T_ee);
  return out;
}

Pose opencv_hand_eye(const std::vector<Pose>& base_T_ee, const std::vector<Pose>& camera_T_board,
                     int method) {
  std::vector<cv::Mat> rg, tg, rc, tc;
  for (std::size_t i = 0; i < base_T_ee.size(); ++i) {
    cv::Mat r, t;
    to_cv(base_T_ee[i], r, t);
    rg.push_back(r.clone());
    tg.push_back(t.clone());
    to_cv(camera_T_board[i], r, t);
    rc.push_back(r.clone());
    tc.push_back(t.clone());
  }
  cv::Mat r, t;
  cv::calibrateHandEye(rg, tg, rc, tc, r, t, static_cast<cv::HandEyeCalibrationMethod>(method));
  Eigen::Matrix3d re;
  Eigen::Vector3d te;
  cv::cv2eigen(r, re);
  cv::cv2eigen(t, te);
  Pose x = Pose::Identity();
  x.linear() = Eigen::Quaterniond(re).normalized().toRotationMatrix();
  x.translation() = te;
  return x;
}

double rotation_spread_deg(const std::vector<Pose>& poses) {
  if (poses.size() < 3) return 0;
  Eigen::MatrixXd v(poses.size(), 3);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Eigen::AngleAxisd aa(poses[0].linear().transpose() * poses[i].linear());
    v.row(i) = (aa.axis() * aa.angle()).transpose();
  }
  const Eigen::RowVector3d mean = v.colwise().mean();
  v.rowwise() -= mean;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(v);
  return svd.singularValues()(1) / std::sqrt(double(poses.size())) * 180 / M_PI;
}

Pose mean_pose(const std::vector<Pose>& poses) {
  Eigen::Vector4d q_sum = Eigen::Vector4d::Zero();
  Eigen::Vector3d t_sum = Eigen::Vector3d::Zero();
  const Eigen::Quaterniond q0(poses.front().linear());
  for (const auto& p : poses) {
    Eigen::Quaterniond q(p.linear());
    if (q.dot(q0) < 0) q.coeffs() = -q.coeffs();
    q_sum += q.coeffs();
    t_sum += p.translation();
  }
  Eigen::Quaterniond q;
  q.coeffs() = q_sum.normalized();
  Pose out = Pose::Identity();
  out.linear() = q.toRotationMatrix();
  out.translation() = t_sum / double(poses.size());
  return out;
}

namespace {

// The joint refinement from the closed-form start (x0, b0).
HandEyeResult refine_hand_eye(const BoardObservations& obs, const std::vector<Pose>& ee,
                              const world::CameraIntrinsics& initial, const HandEyeOptions& o,
                              const Pose& x0, const Pose& b0) {
  const int n = static_cast<int>(obs.views.size());
  HandEyeResult out;
  out.closed_form_ee_T_camera = x0;
  std::array<double, kIntrinsicsSize> k = to_block(initial);
  std::array<double, 6> dx{}, db{};
  std::vector<std::array<double, 6>> de(n, std::array<double, 6>{});
  ceres::Problem problem;
  std::vector<ceres::ResidualBlockId> reproj;
  int corners = 0;
  for (int i = 0; i < n; ++i) {
    for (const auto& t : obs.views[i].tags) {
      auto* cost = new ceres::AutoDiffCostFunction<TagCost, 8, 6, 6, 6, 9>(
          new TagCost{ee[i], x0, {b0, t.board_m, t.px, 1.0 / o.corner_sigma_px}});
      reproj.push_back(
          problem.AddResidualBlock(cost, new ceres::HuberLoss(2 * o.huber_px / o.corner_sigma_px),
                                   de[i].data(), dx.data(), db.data(), k.data()));
      corners += 4;
    }
    if (o.model_robot_pose_error) {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<PosePrior, 6, 6>(
              new PosePrior{1.0 / o.robot_rotation_sigma_rad, 1.0 / o.robot_translation_sigma_m}),
          nullptr, de[i].data());
    } else {
      problem.SetParameterBlockConstant(de[i].data());
    }
  }
  std::vector<ScalarRef> scalars;
  add_pose_scalars(scalars, dx.data(), "ee_T_camera", 0.01, 0.001);
  add_pose_scalars(scalars, db.data(), "base_T_board", 0.01, 0.001);
  add_intrinsics_scalars(scalars, k.data());
  SolveSummary& s = out.summary;
  std::set<int> held;
  for (int i = 12; i < 21; ++i) {
    const bool hold = !o.refine_intrinsics || (i == 20 && !o.estimate_k3);
    if (!hold) continue;
    held.insert(i);
    s.held.push_back(scalars[i].name + (o.refine_intrinsics
                                            ? ": held by the options (estimate_k3 false)"
                                            : ": held by the options (refine_intrinsics false)"));
  }
  s.views = n;
  s.corners = corners;
  s.skipped_images = obs.without_board;
  hold_solve_and_summarise(problem, scalars, held, reproj, o.corner_sigma_px, o.max_iterations, s);
  out.ee_T_camera = apply_delta(x0, dx.data());
  out.base_T_board = apply_delta(b0, db.data());
  out.intrinsics = from_block(k.data(), initial.width_px, initial.height_px);
  for (int i = 0; i < n; ++i) out.corrected_base_T_ee.push_back(apply_delta(ee[i], de[i].data()));
  return out;
}

}  // namespace

HandEyeResult calibrate_hand_eye(const BoardObservations& obs, const std::vector<Pose>& base_T_ee,
                                 const world::CameraIntrinsics& initial, const HandEyeOptions& o) {
  const int n = static_cast<int>(obs.views.size());
  if (n < o.min_views)
    throw_too_few_views("poses", "hand-eye calibration", n, obs.without_board.size(), o.min_views);
  std::vector<Pose> ee, cam_T_board;
  for (const auto& v : obs.views) {
    ee.push_back(base_T_ee.at(v.pose_index));
    cam_T_board.push_back(board_pose_pnp(v, initial));
  }
  const double spread = rotation_spread_deg(ee);
  if (spread < o.min_rotation_spread_deg)
    throw_too_little_rotation("hand-eye calibration", "end effector", spread,
                              o.min_rotation_spread_deg);

  const Pose x0 = opencv_hand_eye(ee, cam_T_board, cv::CALIB_HAND_EYE_PARK);
  std::vector<Pose> boards;
  for (int i = 0; i < n; ++i) boards.push_back(ee[i] * x0 * cam_T_board[i]);
  const Pose b0 = mean_pose(boards);

  HandEyeOptions oi = o;
  HandEyeResult out = refine_hand_eye(obs, ee, initial, oi, x0, b0);
  // The images' weight against the pose priors rests on the corner noise:
  // take it from the fit's own residual and solve again (twice at most).
  for (int pass = 0; o.estimate_corner_sigma && pass < 2 && out.summary.usable; ++pass) {
    const double sigma = std::max(o.min_corner_sigma_px, out.summary.rms_px / std::sqrt(2.0));
    if (std::abs(sigma - oi.corner_sigma_px) < 0.1 * oi.corner_sigma_px) break;
    oi.corner_sigma_px = sigma;
    out = refine_hand_eye(obs, ee, initial, oi, x0, b0);
  }
  if (o.estimate_corner_sigma)
    out.summary.message +=
        fmt::format(" (corner noise taken as {:.3f} px from the residual)", oi.corner_sigma_px);
  return out;
}

}  // namespace dock6d::calibration
