// Pre-dock pose, straight approach on the dock axis, time parametrisation;
// see dock_path.hpp.
#include "skills/plan/dock_path.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "world/model/chain.hpp"

namespace dock6d::skills::plan {
namespace {

bool within(const IkResult& r, const DockPathOptions& o) {
  return r.position_error_m <= o.accept_position_m && r.rotation_error_rad <= o.accept_rotation_rad;
}

// Time to move from a to b with every joint at most fraction * its limit.
double segment_time(const world::kinematics::ChainKinematics& kin, const Eigen::VectorXd& a,
                    const Eigen::VectorXd& b, double fraction) {
  double t = 0;
  for (int j = 0; j < kin.dof(); ++j) {
    t = std::max(t, std::abs(b[j] - a[j]) / (fraction * kin.max_speed()[j]));
  }
  return t;
}

Eigen::Isometry3d along_axis(const Eigen::Isometry3d& goal, const Eigen::Vector3d& normal, double d) {
  Eigen::Isometry3d p = goal;
  p.translation() += d * normal;
  return p;
}

}  // namespace

const char* to_string(DockPathStatus s) {
  switch (s) {
    case DockPathStatus::kOk: return "ok";
    case DockPathStatus::kApproximate: return "approximate";
    case DockPathStatus::kUnreachable: return "unreachable";
    case DockPathStatus::kDiscontinuous: return "discontinuous";
    case DockPathStatus::kBlocked: return "blocked";
    case DockPathStatus::kInvalidInput: return "invalid_input";
  }
  return "?";
}

Eigen::VectorXd DockPath::at(double t) const {
  if (q.empty()) return {};
  if (t <= t_s.front()) return q.front();
  if (t >= t_s.back()) return q.back();
  const auto it = std::upper_bound(t_s.begin(), t_s.end(), t);
  const std::size_t i = static_cast<std::size_t>(it - t_s.begin());
  const double span = t_s[i] - t_s[i - 1];
  const double a = span > 0 ? (t - t_s[i - 1]) / span : 1.0;
  return (1 - a) * q[i - 1] + a * q[i];
}

DockPath plan_dock_path(const world::kinematics::ChainKinematics& kin, IkSolver& solver,
                        const Eigen::VectorXd& q_now, const Eigen::Isometry3d& target_dock,
                        const DockPathOptions& o) {
  DockPath path;
  if (q_now.size() != kin.dof() || !q_now.allFinite() || !target_dock.matrix().allFinite()) {
    path.message = fmt::format("current joints have {} values for {} joints, or are not finite",
                               q_now.size(), kin.dof());
    return path;
  }
  if (!(o.standoff_m > 0) || !(o.approach_step_m > 0) || !(o.speed_fraction > 0) ||
      !(o.approach_speed_m_s > 0) || o.turns_deg.empty()) {
    path.message = "options: standoff, step, speeds must be > 0 and turns non-empty";
    return path;
  }
  const Eigen::VectorXd start = kin.clamped(q_now);
  const Eigen::Vector3d normal = target_dock.linear().col(2);

  // The mating turn: pre-dock and goal solvable, pre-dock joints nearest now.
  struct Choice {
    double turn = 0;
    IkResult pre, goal;
    double distance = std::numeric_limits<double>::infinity();
  };
  Choice best;
  bool found = false;
  for (double turn_deg : o.turns_deg) {
    const double turn = turn_deg * M_PI / 180.0;
    const Eigen::Isometry3d goal = target_dock * world::model::mated_connection(turn);
    IkResult pre = solver.solve(along_axis(goal, normal, o.standoff_m), start);
    if (!within(pre, o)) continue;
    IkResult fin = solver.solve(goal, pre.q);
    if (!within(fin, o)) continue;
    const double distance = (pre.q - start).cwiseAbs().maxCoeff();
    if (distance < best.distance) {
      best = {turn, pre, fin, distance};
      found = true;
    }
  }
  if (!found) {
    path.status = DockPathStatus::kUnreachable;
    path.message = fmt::format(
        "no mating turn gives a pre-dock and a docked pose within {:.1f} mm / {:.1f} deg",
        o.accept_position_m * 1e3, o.accept_rotation_rad * 180 / M_PI);
    return path;
  }
  path.turn_rad = best.turn;
  path.goal = target_dock * world::model::mated_connection(best.turn);
  path.pre_dock = along_axis(path.goal, normal, o.standoff_m);

  // Transfer: joint-space line(s) from now to the pre-dock joints.
  const Eigen::VectorXd& q_pre = best.pre.q;
  auto intrudes = [&](const Eigen::VectorXd& q) {
    const Eigen::Vector3d d = kin.end_dock(q).translation() - target_dock.translation();
    const double h = d.dot(normal);
    return h < o.clearance_m && (d - h * normal).norm() < o.keep_out_radius_m;
  };
  // Waypoints after `from` up to `to`; false if one enters the keep-out zone.
  auto line = [&](const Eigen::VectorXd& from, const Eigen::VectorXd& to,
                  std::vector<Eigen::VectorXd>& out) {
    const int n = std::max(
        1, static_cast<int>(std::ceil((to - from).cwiseAbs().maxCoeff() / o.max_transfer_step_rad)));
    bool clear = true;
    for (int s = 1; s <= n; ++s) {
      out.push_back(from + (to - from) * (double(s) / n));
      // The last transfer waypoint is the pre-dock pose, above the face.
      clear = clear && !intrudes(out.back());
    }
    return clear;
  };
  std::vector<Eigen::VectorXd> transfer;
  if (!line(start, q_pre, transfer)) {
    transfer.clear();
    const IkResult high =
        solver.solve(along_axis(path.goal, normal, o.standoff_m + o.detour_height_m), start);
    const bool clear = within(high, o) && line(start, high.q, transfer) && line(high.q, q_pre, transfer);
    if (!clear) {
      path.status = DockPathStatus::kBlocked;
      path.message = fmt::format(
          "the transfer to the pre-dock pose enters the keep-out zone about the target ({:.0f} mm "
          "radius, {:.0f} mm above the face), directly and via the detour point",
          o.keep_out_radius_m * 1e3, o.clearance_m * 1e3);
      return path;
    }
    path.detour = true;
  }
  const int transfer_steps = static_cast<int>(transfer.size());
  path.q.push_back(start);
  path.t_s.push_back(0.0);
  for (const Eigen::VectorXd& q : transfer) {
    path.t_s.push_back(path.t_s.back() + segment_time(kin, path.q.back(), q, o.speed_fraction));
    path.q.push_back(q);
  }
  path.approach_begin = path.q.size() - 1;

  // Approach: poses on the axis from the standoff to press_m past the face.
  bool exact = best.pre.status == IkStatus::kSolved;
  path.worst_position_error_m = best.pre.position_error_m;
  path.worst_rotation_error_rad = best.pre.rotation_error_rad;
  // Near a singularity a full step can need a large joint change: the step
  // is halved (down to 1/32) before the approach is called discontinuous.
  const double length = o.standoff_m + o.press_m;
  const double nominal = length / std::max(1, static_cast<int>(std::ceil(length / o.approach_step_m)));
  const double end_d = -o.press_m;
  double d_now = o.standoff_m;
  double step = nominal;
  int steps = 0;
  while (d_now > end_d + 1e-12) {
    const double d = std::max(end_d, d_now - step);
    const IkResult r = solver.solve(along_axis(path.goal, normal, d), path.q.back());
    const double jump = (r.q - path.q.back()).cwiseAbs().maxCoeff();
    if (jump > o.max_approach_step_rad) {
      if (step > nominal / 32) {
        step *= 0.5;
        continue;
      }
      path.status = DockPathStatus::kDiscontinuous;
      path.message = fmt::format("the approach {:.2f} mm from the face needs a {:.2f} rad joint "
                                 "jump (limit {:.2f}) even in {:.3f} mm steps",
                                 d_now * 1e3, jump, o.max_approach_step_rad, step * 1e3);
      return path;
    }
    if (!within(r, o)) {
      path.status = DockPathStatus::kUnreachable;
      path.message = fmt::format("the approach {:.1f} mm from the face is {:.2f} mm / {:.2f} deg off",
                                 d * 1e3, r.position_error_m * 1e3, r.rotation_error_rad * 180 / M_PI);
      return path;
    }
    exact = exact && r.status == IkStatus::kSolved;
    path.worst_position_error_m = std::max(path.worst_position_error_m, r.position_error_m);
    path.worst_rotation_error_rad = std::max(path.worst_rotation_error_rad, r.rotation_error_rad);
    const double dt = std::max(segment_time(kin, path.q.back(), r.q, o.speed_fraction),
                               (d_now - d) / o.approach_speed_m_s);
    path.t_s.push_back(path.t_s.back() + dt);
    path.q.push_back(r.q);
    d_now = d;
    step = nominal;
    ++steps;
  }
  path.status = exact ? DockPathStatus::kOk : DockPathStatus::kApproximate;
  path.message = fmt::format(
      "{}: {} transfer{} + {} approach waypoints, {:.2f} s, turn {:.0f} deg, worst {:.3f} mm / {:.3f} deg",
      to_string(path.status), transfer_steps, path.detour ? " (via the detour point)" : "", steps, path.duration_s(), best.turn * 180 / M_PI,
      path.worst_position_error_m * 1e3, path.worst_rotation_error_rad * 180 / M_PI);
  return path;
}

}  // namespace dock6d::skills::plan
