// `locate` frame math and robust pose averaging (see locate.hpp).
#include "skills/locate/locate.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace dock6d::skills::locate {

Pose target_dock_in_base(const Pose& end_dock_in_base, const Pose& camera_in_end_dock,
                         const Pose& tag_in_camera, const Pose& dock_in_tag) {
  return end_dock_in_base * camera_in_end_dock * tag_in_camera * dock_in_tag;
}

Pose target_dock_in_base(const world::kinematics::ChainKinematics& kin, const Eigen::VectorXd& q,
                         const Pose& camera_in_end_dock, const Pose& tag_in_camera,
                         const Pose& dock_in_tag) {
  if (q.size() != kin.dof())
    throw std::invalid_argument("target_dock_in_base: joint vector has " +
                                std::to_string(q.size()) + " entries, the chain has " +
                                std::to_string(kin.dof()) + " joints");
  // The camera stays on the module it is bolted to when the arm grows: its
  // dock, not the grown arm's end dock.
  const world::kinematics::FrameRef cam = kin.camera_ref();
  if (cam.joint == kin.end_dock_ref().joint)
    return target_dock_in_base(kin.end_dock(q), camera_in_end_dock, tag_in_camera, dock_in_tag);
  const world::kinematics::FrameRef cam_dock{cam.joint, cam.offset * camera_in_end_dock.inverse()};
  return target_dock_in_base(kin.frame(q, cam_dock), camera_in_end_dock, tag_in_camera,
                             dock_in_tag);
}

bool PoseAverageOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (!(inlier_distance_m > 0)) return fail("inlier_distance_m must be > 0");
  if (!(inlier_angle_rad > 0)) return fail("inlier_angle_rad must be > 0");
  if (!(min_inlier_fraction > 0 && min_inlier_fraction <= 1))
    return fail("min_inlier_fraction must be in (0, 1]");
  if (iterations < 0) return fail("iterations must be >= 0");
  return true;
}

namespace {

double angle_between(const Pose& a, const Pose& b) {
  return Eigen::AngleAxisd(a.rotation().transpose() * b.rotation()).angle();
}

Pose average(const std::vector<Pose>& samples, const std::vector<bool>& use) {
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  int n = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!use[i]) continue;
    t += samples[i].translation();
    const Eigen::Quaterniond q(samples[i].rotation());
    const Eigen::Vector4d v(q.w(), q.x(), q.y(), q.z());
    m += v * v.transpose();
    ++n;
  }
  Pose out = Pose::Identity();
  if (n == 0) return out;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(m);
  const Eigen::Vector4d v = eig.eigenvectors().col(3);  // largest eigenvalue last
  out.linear() = Eigen::Quaterniond(v(0), v(1), v(2), v(3)).normalized().toRotationMatrix();
  out.translation() = t / n;
  return out;
}

}  // namespace

PoseAverage robust_mean(const std::vector<Pose>& samples, const PoseAverageOptions& o) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument("PoseAverageOptions: " + why);
  PoseAverage out;
  out.samples = static_cast<int>(samples.size());
  out.inlier.assign(samples.size(), false);
  if (samples.empty()) {
    out.message = "no samples";
    return out;
  }
  auto cost = [&](const Pose& a, const Pose& b) {
    const double dp = (a.translation() - b.translation()).norm() / o.inlier_distance_m;
    const double da = angle_between(a, b) / o.inlier_angle_rad;
    return std::min(dp * dp + da * da, 4.0);  // truncated: far outliers count the same
  };
  auto is_inlier = [&](const Pose& s, const Pose& ref) {
    return (s.translation() - ref.translation()).norm() <= o.inlier_distance_m &&
           angle_between(s, ref) <= o.inlier_angle_rad;
  };

  // 1. Medoid.
  std::size_t best = 0;
  double best_cost = HUGE_VAL;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    double c = 0;
    for (std::size_t j = 0; j < samples.size(); ++j) c += cost(samples[i], samples[j]);
    if (c < best_cost) {
      best_cost = c;
      best = i;
    }
  }
  // 2. Inliers around the estimate, average, repeat until stable.
  Pose estimate = samples[best];
  std::vector<bool> use(samples.size());
  for (int round = 0; round <= o.iterations; ++round) {
    for (std::size_t i = 0; i < samples.size(); ++i) use[i] = is_inlier(samples[i], estimate);
    const bool stable = round > 0 && use == out.inlier;
    out.inlier = use;
    estimate = average(samples, use);
    if (stable) break;
  }
  out.mean = estimate;
  out.inliers = static_cast<int>(std::count(out.inlier.begin(), out.inlier.end(), true));
  double sp = 0, sa = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!out.inlier[i]) continue;
    sp += (samples[i].translation() - estimate.translation()).squaredNorm();
    sa += std::pow(angle_between(samples[i], estimate), 2);
  }
  if (out.inliers > 0) {
    out.position_rms_m = std::sqrt(sp / out.inliers);
    out.angle_rms_rad = std::sqrt(sa / out.inliers);
  }
  if (out.inliers == 0 || out.inliers < o.min_inlier_fraction * out.samples) {
    out.message = "only " + std::to_string(out.inliers) + " of " + std::to_string(out.samples) +
                  " samples agree (need " + std::to_string(o.min_inlier_fraction * 100) + " %)";
    return out;
  }
  out.ok = true;
  return out;
}

}  // namespace dock6d::skills::locate
