// Intrinsics from tag-board views (see intrinsics_calibration.hpp).
#include "calibration/intrinsics_calibration.hpp"

#include <fmt/format.h>

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <set>

#include "calibration/calibration_error.hpp"
#include "calibration/camera_model.hpp"
#include "calibration/solver_support.hpp"

namespace dock6d::calibration {
namespace {

// One tag's 4 corners in one view: camera_T_board = T0 * D(delta).
struct TagCost {
  Pose t0;
  std::array<Eigen::Vector3d, 4> board_m;
  std::array<Eigen::Vector2d, 4> px;
  double inv_sigma;

  template <typename T>
  bool operator()(const T* delta, const T* k, T* r) const {
    const Rigid<T> cam_T_board = Rigid<T>::from(t0) * pose_delta(delta);
    for (int c = 0; c < 4; ++c) {
      const Eigen::Matrix<T, 3, 1> p = cam_T_board * board_m[c].cast<T>();
      const Eigen::Matrix<T, 2, 1> uv = project(k, p);
      r[2 * c] = (uv.x() - T(px[c].x())) * T(inv_sigma);
      r[2 * c + 1] = (uv.y() - T(px[c].y())) * T(inv_sigma);
    }
    return true;
  }
};

}  // namespace

Pose board_pose_pnp(const BoardView& view, const world::CameraIntrinsics& k) {
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  for (const auto& t : view.tags)
    for (int c = 0; c < 4; ++c) {
      obj.emplace_back(t.board_m[c].x(), t.board_m[c].y(), t.board_m[c].z());
      img.emplace_back(t.px[c].x(), t.px[c].y());
    }
  const cv::Mat kmat = (cv::Mat_<double>(3, 3) << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  cv::Mat dist(1, 5, CV_64F, cv::Scalar(0));
  for (std::size_t i = 0; i < k.distortion.size() && i < 5; ++i)
    dist.at<double>(0, int(i)) = k.distortion[i];
  cv::Mat rvec, tvec;
  // IPPE for the planar board's first guess, then the iterative refinement.
  std::vector<cv::Mat> rs, ts;
  cv::solvePnPGeneric(obj, img, kmat, dist, rs, ts, false, cv::SOLVEPNP_IPPE);
  if (!rs.empty()) {
    rvec = rs[0];
    tvec = ts[0];
    cv::solvePnP(obj, img, kmat, dist, rvec, tvec, true, cv::SOLVEPNP_ITERATIVE);
  } else {
    cv::solvePnP(obj, img, kmat, dist, rvec, tvec, false, cv::SOLVEPNP_ITERATIVE);
  }
  cv::Mat r;
  cv::Rodrigues(rvec, r);
  Eigen::Matrix3d re;
  cv::cv2eigen(r, re);
  Pose p = Pose::Identity();
  p.linear() = re;
  p.translation() = Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
  return p;
}

double board_tilt_spread_deg(const std::vector<Pose>& camera_T_board) {
  double best = 0;
  for (std::size_t i = 0; i < camera_T_board.size(); ++i)
    for (std::size_t j = i + 1; j < camera_T_board.size(); ++j) {
      const Eigen::Vector3d a = camera_T_board[i].linear().col(2);
      const Eigen::Vector3d b = camera_T_board[j].linear().col(2);
      best = std::max(best, std::acos(std::clamp(a.dot(b), -1.0, 1.0)));
    }
  return best * 180 / M_PI;
}

IntrinsicsResult calibrate_intrinsics(const BoardObservations& obs,
                                      const world::CameraIntrinsics& initial,
                                      const IntrinsicsOptions& o) {
  const int n = static_cast<int>(obs.views.size());
  if (n < o.min_views)
    throw_too_few_views("views", "intrinsics", n, obs.without_board.size(), o.min_views);
  IntrinsicsResult out;
  for (const auto& v : obs.views) out.camera_T_board.push_back(board_pose_pnp(v, initial));
  const double spread = board_tilt_spread_deg(out.camera_T_board);
  if (spread < o.min_tilt_spread_deg)
    throw DegenerateDataError(fmt::format(
        "too little rotation for the intrinsics: the board's normal turns at most {:.1f} deg "
        "between views, need at least {:.1f} deg (tilt the board or the camera more)",
        spread, o.min_tilt_spread_deg));

  std::array<double, kIntrinsicsSize> k = to_block(initial);
  std::vector<std::array<double, 6>> deltas(n, std::array<double, 6>{});
  ceres::Problem problem;
  std::vector<ceres::ResidualBlockId> reproj;
  int corners = 0;
  for (int i = 0; i < n; ++i)
    for (const auto& t : obs.views[i].tags) {
      auto* cost = new ceres::AutoDiffCostFunction<TagCost, 8, 6, 9>(
          new TagCost{out.camera_T_board[i], t.board_m, t.px, 1.0 / o.corner_sigma_px});
      reproj.push_back(
          problem.AddResidualBlock(cost, new ceres::HuberLoss(2 * o.huber_px / o.corner_sigma_px),
                                   deltas[i].data(), k.data()));
      corners += 4;
    }
  std::vector<ScalarRef> scalars;
  add_intrinsics_scalars(scalars, k.data());
  std::set<int> held;
  SolveSummary& s = out.summary;
  if (!o.estimate_tangential) {
    held.insert(6);
    held.insert(7);
    s.held.push_back("p1: held by the options (estimate_tangential false)");
    s.held.push_back("p2: held by the options (estimate_tangential false)");
  }
  if (!o.estimate_k3) {
    held.insert(8);
    s.held.push_back("k3: held by the options (estimate_k3 false)");
  }
  s.views = n;
  s.corners = corners;
  s.skipped_images = obs.without_board;
  hold_solve_and_summarise(problem, scalars, held, reproj, o.corner_sigma_px, o.max_iterations, s);
  out.intrinsics = from_block(k.data(), initial.width_px, initial.height_px);
  for (int i = 0; i < n; ++i)
    out.camera_T_board[i] = apply_delta(out.camera_T_board[i], deltas[i].data());
  return out;
}

}  // namespace dock6d::calibration
