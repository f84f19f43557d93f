// The docking path; see dock_path.hpp.
#include "skills/docking/dock_path.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

namespace dock6d::skills::docking {

std::unique_ptr<plan::IkSolver> make_tracking_solver(const world::kinematics::ChainKinematics& kin) {
  return plan::make_ik_solver("fast", kin,
                              {{"max_attempts", 1}, {"max_iterations_per_attempt", 300}, {"max_step_rad", 0.2}});
}

Pose mated_pose(const Pose& target, int k, int twists) {
  Pose p = target;
  p.linear() = target.linear() * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix() *
               Eigen::AngleAxisd(2 * M_PI * k / std::max(1, twists), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return p;
}

namespace {

Pose along_axis(const Pose& dock, const Pose& target, double d) {
  Pose p = dock;
  p.translation() += target.linear().col(2) * d;
  return p;
}

Pose interpolate(const Pose& a, const Pose& b, double s) {
  Pose p = Pose::Identity();
  p.translation() = (1 - s) * a.translation() + s * b.translation();
  const Eigen::Quaterniond qa(a.linear()), qb(b.linear());
  p.linear() = qa.slerp(s, qb).normalized().toRotationMatrix();
  return p;
}

}  // namespace

bool cartesian_segment(plan::IkSolver& tracker,
                       const Pose& a, const Pose& b, int steps, Eigen::VectorXd& q,
                       std::vector<Eigen::VectorXd>& out, double max_error_m, double max_angle_error_rad,
                       double max_joint_jump_rad, std::string* why_not, double error_slope) {
  steps = std::max(1, steps);
  for (int i = 1; i <= steps; ++i) {
    const Pose w = interpolate(a, b, static_cast<double>(i) / steps);
    const plan::IkResult r = tracker.solve(w, q);
    const double allowed = max_error_m + error_slope * (w.translation() - a.translation()).norm();
    const double allowed_angle = max_angle_error_rad + error_slope * (w.translation() - a.translation()).norm() * 3.0;
    if (r.position_error_m > allowed || r.rotation_error_rad > allowed_angle) {
      if (why_not)
        *why_not = fmt::format("waypoint {}/{} out of reach ({:.1f} mm, {:.1f} deg off)", i, steps,
                               r.position_error_m * 1000, r.rotation_error_rad * 180 / M_PI);
      return false;
    }
    const double jump = (r.q - q).cwiseAbs().maxCoeff();
    if (jump > max_joint_jump_rad) {
      if (why_not) *why_not = fmt::format("joint jump of {:.2f} rad at waypoint {}/{}", jump, i, steps);
      return false;
    }
    q = r.q;
    out.push_back(q);
  }
  return true;
}

std::optional<DockPath> plan_dock_path(const world::kinematics::ChainKinematics& kin,
                                       plan::IkSolver& solver, plan::IkSolver& tracker,
                                       const Pose& target_dock, const Eigen::VectorXd& q_now,
                                       const DockPathOptions& o, std::string* why_not) {
  std::optional<DockPath> best;
  double best_distance = std::numeric_limits<double>::infinity();
  std::string last_why = "no twist tried";
  const Pose start = kin.end_dock(q_now);
  for (int k = 0; k < std::max(1, o.twists); ++k) {
    const Pose dock = mated_pose(target_dock, k, o.twists);
    const Pose pre = along_axis(dock, target_dock, o.standoff_m);
    const Pose hover = along_axis(dock, target_dock, o.hover_m);
    // The dock pose with the mission's solver, refined by the tracker.
    plan::IkResult at_dock = solver.solve(dock, q_now);
    if (at_dock.status != plan::IkStatus::kSolved) {
      const plan::IkResult refined = tracker.solve(dock, at_dock.q);
      if (refined.position_error_m + refined.rotation_error_rad * 0.1 <
          at_dock.position_error_m + at_dock.rotation_error_rad * 0.1)
        at_dock = refined;
    }
    if (at_dock.position_error_m > o.max_position_error_m || at_dock.rotation_error_rad > o.max_angle_error_rad) {
      last_why = fmt::format("twist {}: dock pose out of reach ({:.1f} mm, {:.1f} deg off)", k,
                             at_dock.position_error_m * 1000, at_dock.rotation_error_rad * 180 / M_PI);
      continue;
    }
    DockPath path;
    path.dof = kin.dof();
    path.target_dock = target_dock;
    path.pre_dock = pre;
    path.dock = dock;
    path.solver = solver.name();
    const auto steps = [](const Pose& a, const Pose& b, double step) {
      const double d = (a.translation() - b.translation()).norm();
      const double ang = Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
      return static_cast<int>(std::ceil(std::max(d / step, ang / 0.08)));
    };
    // Backwards from the dock configuration the solver chose: up the axis to
    // the pre-dock pose and on to the hover pose, each waypoint seeded by the
    // one below it, so the approach is one continuous branch.
    const Pose end = along_axis(dock, target_dock, -o.overtravel_m);
    Eigen::VectorXd q = at_dock.q;
    {
      const plan::IkResult r = tracker.solve(end, q);
      if (r.position_error_m < o.max_position_error_m + o.overtravel_m) q = r.q;
    }
    std::vector<Eigen::VectorXd> up;  // end -> pre -> hover
    up.push_back(q);
    std::string why;
    if (!cartesian_segment(tracker, end, pre, steps(end, pre, o.approach_step_m), q, up,
                           o.max_position_error_m + o.overtravel_m, o.max_angle_error_rad, o.max_joint_jump_rad, &why,
                           o.approach_cone)) {
      last_why = fmt::format("twist {}: approach: {}", k, why);
      continue;
    }
    const std::size_t pre_index = up.size() - 1;
    if (!cartesian_segment(tracker, pre, hover, steps(pre, hover, o.approach_step_m * 2), q, up,
                           o.max_transit_error_m + o.approach_cone * o.standoff_m, 8 * M_PI / 180,
                           o.max_joint_jump_rad, &why, o.approach_cone)) {
      last_why = fmt::format("twist {}: hover: {}", k, why);
      continue;
    }
    // Transit: joint space from now to the hover configuration, if the end
    // dock keeps clear of the target's dock plane on the way.
    const Eigen::VectorXd& q_hover = up.back();
    const double jump = (q_hover - q_now).cwiseAbs().maxCoeff();
    const int n = std::max(2, static_cast<int>(std::ceil(jump / 0.05)));
    bool clear = true;
    const Eigen::Vector3d normal = target_dock.linear().col(2);
    for (int i = 1; i <= n; ++i) {
      const Eigen::VectorXd qi = q_now + (q_hover - q_now) * (static_cast<double>(i) / n);
      const double height = normal.dot(kin.end_dock(qi).translation() - target_dock.translation());
      const Eigen::Vector3d off = kin.end_dock(qi).translation() - target_dock.translation();
      const double lateral = (off - normal * normal.dot(off)).norm();
      if (height < o.standoff_m * 0.9 && lateral < 0.08) clear = false;
      path.transit.push_back(qi);
    }
    if (!clear) {
      last_why = fmt::format("twist {}: the joint-space transit would pass through the target", k);
      continue;
    }
    for (std::size_t i = up.size() - 1; i > pre_index; --i) path.transit.push_back(up[i - 1]);
    for (std::size_t i = pre_index + 1; i-- > 0;) path.approach.push_back(up[i]);
    (void)start;
    const plan::IkResult check = tracker.solve(dock, path.approach.back());
    path.dock_position_error_m = check.position_error_m;
    path.dock_angle_error_rad = check.rotation_error_rad;
    // Prefer the twist whose dock pose is nearest the current joints.
    const double distance = (path.approach.back() - q_now).norm();
    if (distance < best_distance) {
      best_distance = distance;
      best = std::move(path);
    }
  }
  if (!best && why_not) *why_not = last_why;
  return best;
}

}  // namespace dock6d::skills::docking
