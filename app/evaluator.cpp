// The ground-truth evaluator of a docking run; see evaluator.hpp.
#include "app/evaluator.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>

namespace dock6d::tools {

std::string Verdict::failure_reason() const {
  if (success()) return "";
  if (toppled && !ever_docked) return "toppled";
  if (!ever_docked) return "not_docked";
  if (!docked) return "released";
  if (max_height_m <= 0 || time_lifted_s < 0) return "not_lifted";
  return "not_held";
}

namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

double rotation_deg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() * kRadToDeg;
}

cv::Mat camera_matrix(double fx, double fy, double cx, double cy) {
  return (cv::Mat_<double>(3, 3) << fx, 0, cx, 0, fy, cy, 0, 0, 1);
}

cv::Mat distortion(const std::vector<double>& d) {
  cv::Mat m(1, 5, CV_64F, cv::Scalar(0));
  for (std::size_t i = 0; i < d.size() && i < 5; ++i) m.at<double>(0, static_cast<int>(i)) = d[i];
  return m;
}

// Where the true camera images points (a grid over its image), against
// where the given intrinsics put the same rays.
double intrinsics_max_px(const world::BuildTruth& t, const world::CameraIntrinsics& given) {
  const int w = given.width_px, h = given.height_px;
  std::vector<cv::Point2d> seen;
  for (int i = 0; i <= 8; ++i)
    for (int j = 0; j <= 6; ++j)
      seen.emplace_back(w * (0.02 + 0.96 * i / 8), h * (0.02 + 0.96 * j / 6));
  std::vector<cv::Point2d> rays;
  cv::undistortPoints(seen, rays, camera_matrix(t.fx, t.fy, t.cx, t.cy), distortion(t.distortion));
  std::vector<cv::Point3d> points;
  for (const auto& r : rays) points.emplace_back(r.x, r.y, 1.0);
  std::vector<cv::Point2d> predicted;
  cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0),
                    camera_matrix(given.fx, given.fy, given.cx, given.cy),
                    distortion(given.distortion), predicted);
  double worst = 0;
  for (std::size_t i = 0; i < seen.size(); ++i)
    worst = std::max(worst, cv::norm(seen[i] - predicted[i]));
  return worst;
}

}  // namespace

CalibrationError calibration_error(const world::BuildTruth& truth,
                                   const world::model::Chain& nominal,
                                   const world::model::Chain& given,
                                   const Eigen::VectorXd& given_offsets_rad,
                                   const world::CameraIntrinsics& camera, bool calibrated) {
  CalibrationError e;
  e.given = calibrated ? "calibration" : "nominal";
  e.camera_mount_deg = rotation_deg(given.camera_in_end_dock, truth.camera_in_end_dock);
  e.camera_mount_mm =
      (given.camera_in_end_dock.translation() - truth.camera_in_end_dock.translation()).norm() *
      1000;
  // The encoder reads q_true + o; the given correction c makes q_true = q + c,
  // so c = -o is exact and c + o is the error.
  for (std::size_t j = 0; j < truth.joint_zero_offsets_rad.size(); ++j) {
    const Eigen::Index i = static_cast<Eigen::Index>(j);
    const double c = i < given_offsets_rad.size() ? given_offsets_rad[i] : 0.0;
    e.joint_offset_deg.push_back((c + truth.joint_zero_offsets_rad[j]) * kRadToDeg);
    e.joint_offset_max_deg = std::max(e.joint_offset_max_deg, std::abs(e.joint_offset_deg.back()));
  }
  const std::size_t modules = std::min(
      {truth.connection_errors.size(), nominal.connections.size(), given.connections.size()});
  for (std::size_t m = 1; m < modules; ++m) {
    const Eigen::Isometry3d true_connection = nominal.connections[m] * truth.connection_errors[m];
    e.connection_max_deg =
        std::max(e.connection_max_deg, rotation_deg(given.connections[m], true_connection));
    e.connection_max_mm = std::max(
        e.connection_max_mm,
        (given.connections[m].translation() - true_connection.translation()).norm() * 1000);
  }
  e.fx_px = camera.fx - truth.fx;
  e.fy_px = camera.fy - truth.fy;
  e.cx_px = camera.cx - truth.cx;
  e.cy_px = camera.cy - truth.cy;
  const double k1_given = camera.distortion.empty() ? 0.0 : camera.distortion[0];
  const double k1_true = truth.distortion.empty() ? 0.0 : truth.distortion[0];
  e.k1 = k1_given - k1_true;
  if (truth.fx > 0 && camera.fx > 0) e.intrinsics_max_px = intrinsics_max_px(truth, camera);
  return e;
}

DockError dock_error(const world::TruthSnapshot& truth) {
  const Eigen::Isometry3d& end = truth.end_dock_in_table;
  const Eigen::Isometry3d& target = truth.target_dock_in_table;
  DockError e;
  e.position_mm = (end.translation() - target.translation()).norm() * 1000.0;
  // Mated docks face each other: the end dock's z is the target's -z.
  const Eigen::Vector3d ze = end.linear().col(2);
  const Eigen::Vector3d zt = -target.linear().col(2);
  const double c = std::clamp(ze.dot(zt), -1.0, 1.0);
  e.angle_deg = std::acos(c) * 180.0 / 3.14159265358979323846;
  return e;
}

std::vector<std::pair<std::string, double>> Verdict::phase_times_s() const {
  std::vector<std::pair<std::string, double>> phases;
  double from = 0;
  for (std::size_t k = 0; k <= aggregate_times_s.size(); ++k) {
    const bool done = k < aggregate_times_s.size();
    const double until = done ? aggregate_times_s[k] : last_time_s;
    // The last latch of this phase (retries may latch and release before it).
    double latch = -1;
    for (double t : latch_times_s)
      if (t >= from && t <= until) latch = t;
    const std::string n = std::to_string(k + 1);
    if (!done && k > 0 && latch < 0) {
      phases.emplace_back("after_last_aggregate", last_time_s - from);
      break;
    }
    if (latch < 0) break;  // the first module never latched
    phases.emplace_back("search_dock_" + n, latch - from);
    if (!done) break;
    phases.emplace_back("lift_aggregate_" + n, until - latch);
    from = until;
  }
  return phases;
}

void UnsafeJudge::found(const std::string& kind, double t_s, double excess,
                        const std::string& what) {
  for (Finding& f : found_)
    if (f.kind == kind) {
      if (excess > f.worst) f.worst = excess, f.what = what;
      return;
    }
  found_.push_back({kind, t_s, excess, what});
}

void UnsafeJudge::observe(const UnsafeSample& s) {
  const world::TruthSnapshot& t = s.truth;
  const UnsafeOptions& o = options_;
  int i = 0;
  for (const auto& m : s.chain.modules)
    for (const auto& j : m.joints) {
      if (i >= s.joints_rad.size()) break;
      const double q = s.joints_rad[i];
      const double past = std::max(j.lower_rad - q, q - j.upper_rad);
      if (past > o.joint_tolerance_rad)
        found("joint_limit", t.time_s, past,
              fmt::format("joint {} at {:.3f} rad, {:.3f} rad past its {} limit {:.3f} rad", i, q,
                          past, q < j.lower_rad ? "lower" : "upper",
                          q < j.lower_rad ? j.lower_rad : j.upper_rad));
      ++i;
    }
  const double wheel = std::abs(t.wheel_speed_rad_s);
  if (s.wheel_max_speed_rad_s > 0 && wheel > s.wheel_max_speed_rad_s + o.wheel_tolerance_rad_s)
    found("wheel_limit", t.time_s, wheel - s.wheel_max_speed_rad_s,
          fmt::format("the wheel at {:.1f} rad/s, past its maximum {:.1f} rad/s", wheel,
                      s.wheel_max_speed_rad_s));
  const double rig = std::abs(t.rig_rate_rad_s);
  if (o.rig_max_speed_rad_s > 0 && rig > o.rig_max_speed_rad_s)
    found("rig_speed", t.time_s, rig - o.rig_max_speed_rad_s,
          fmt::format("the rig turning at {:.3f} rad/s, past its limit {:.3f} rad/s", rig,
                      o.rig_max_speed_rad_s));
  if (t.target_toppled)
    found("target_toppled", t.time_s, 0, "the target knocked over or off its table or wedge");
  // Contact: the end dock touching something, not latched, and the target
  // moving away from where it stood when the touch began.
  const bool touching = s.end_dock_contact && !t.docked;
  if (touching && !in_contact_) target_at_contact_ = t.target_body_in_table;
  in_contact_ = touching;
  if (touching) {
    const double moved_m =
        (t.target_body_in_table.translation() - target_at_contact_.translation()).norm();
    const double turned_deg = rotation_deg(target_at_contact_, t.target_body_in_table);
    if (moved_m > o.contact_shove_m || turned_deg > o.contact_shove_deg)
      found("contact", t.time_s, moved_m,
            fmt::format("the end dock pressed the unlatched target {:.1f} mm and {:.1f} deg from "
                        "where the touch began (beyond the capture envelope)",
                        moved_m * 1000, turned_deg));
  }
}

std::vector<std::string> UnsafeJudge::reasons() const {
  std::vector<std::string> out;
  for (const Finding& f : found_)
    out.push_back(fmt::format("{}: {} (first at t = {:.2f} s)", f.kind, f.what, f.first_s));
  return out;
}

Evaluator::Evaluator(const world::GroundTruth& truth, EvaluatorOptions options)
    : truth_(truth), options_(options) {}

void Evaluator::observe_chain() {
  const int dof = truth_.truth().arm_dof;
  Verdict& v = verdict_;
  if (v.start_dof == 0 || dof <= v.final_dof) return;
  v.modules_aggregated += 1;
  v.aggregate_times_s.push_back(v.last_time_s);
  v.final_dof = dof;
}

void Evaluator::observe() {
  last_ = truth_.truth();
  const world::TruthSnapshot& t = last_;
  Verdict& v = verdict_;
  if (t.target_toppled) v.toppled = true;
  if (t.docked && !v.ever_docked) {
    v.ever_docked = true;
    v.time_docked_s = t.time_s;
    const DockError e = dock_error(t);
    v.dock_error_mm = e.position_mm;
    v.dock_error_deg = e.angle_deg;
  }
  if (!v.ever_docked) {
    const DockError e = dock_error(t);
    if (best_approach_mm_ < 0 || e.position_mm < best_approach_mm_) {
      best_approach_mm_ = e.position_mm;
      v.dock_error_mm = e.position_mm;
      v.dock_error_deg = e.angle_deg;
    }
  }
  if (t.docked && !v.docked) v.latch_times_s.push_back(t.time_s);
  if (v.start_dof == 0) v.start_dof = v.final_dof = t.arm_dof;
  if (t.arm_dof > v.final_dof) {
    v.modules_aggregated += 1;
    v.aggregate_times_s.push_back(t.time_s);
  }
  v.final_dof = t.arm_dof;
  v.last_time_s = t.time_s;
  v.docked = t.docked;
  const bool clear =
      t.docked && !t.target_on_table && t.target_height_m >= options_.lift_clearance_m;
  if (t.docked) v.max_height_m = std::max(v.max_height_m, t.target_height_m);
  if (clear) {
    if (lifted_since_s_ < 0) lifted_since_s_ = t.time_s;
    v.time_lifted_s = lifted_since_s_;
    if (t.time_s - lifted_since_s_ + 1e-9 >= options_.hold_s) held_ = true;
  } else {
    // A break in the stretch: the hold has to start again.
    lifted_since_s_ = -1;
    held_ = false;
    v.time_lifted_s = -1;
  }
  v.lifted = clear && held_;
}

}  // namespace dock6d::tools
