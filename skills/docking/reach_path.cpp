// The aggregated arm's reach planner; see reach_path.hpp.
#include "skills/docking/reach_path.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>

namespace dock6d::skills::docking {
namespace {

using world::kinematics::ChainKinematics;
using world::kinematics::FrameRef;
using Pose = Eigen::Isometry3d;

// Uniform in [0, 1) from the top 53 bits (the same on every platform).
double unit_draw(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

std::vector<Eigen::VectorXd> joint_line(const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                                        double step_rad) {
  const int n = std::max(2, static_cast<int>(std::ceil((b - a).cwiseAbs().maxCoeff() / step_rad)));
  std::vector<Eigen::VectorXd> out;
  out.reserve(static_cast<std::size_t>(n));
  for (int i = 1; i < n; ++i) out.push_back(a + (b - a) * (static_cast<double>(i) / n));
  out.push_back(b);
  return out;
}

// An oriented box: its pose (centre, axes) and half-sizes.
struct Obb {
  Pose pose;
  Eigen::Vector3d half;
};

// A joint next to a carried module's latched dock and its free range.
struct LatchJoint {
  int joint;
  double free_lo_rad, free_hi_rad;
};

// Separating-axis test of two oriented boxes, each grown by margin_m.
bool boxes_overlap(const Obb& a, const Obb& b, double margin_m) {
  const Eigen::Matrix3d& ra = a.pose.linear();
  const Eigen::Matrix3d& rb = b.pose.linear();
  const Eigen::Vector3d ha = a.half.array() + margin_m, hb = b.half.array() + margin_m;
  const Eigen::Vector3d d = b.pose.translation() - a.pose.translation();
  const auto separated_along = [&](const Eigen::Vector3d& axis) {
    const double n = axis.norm();
    if (n < 1e-9) return false;  // parallel edges: covered by the face axes
    const Eigen::Vector3d u = axis / n;
    const double reach_a = (ra.transpose() * u).cwiseAbs().dot(ha);
    const double reach_b = (rb.transpose() * u).cwiseAbs().dot(hb);
    return std::abs(d.dot(u)) > reach_a + reach_b;
  };
  for (int i = 0; i < 3; ++i)
    if (separated_along(ra.col(i)) || separated_along(rb.col(i))) return false;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (separated_along(ra.col(i).cross(rb.col(j)))) return false;
  return true;
}

}  // namespace

int carried_module_contacts(const ChainKinematics& kin, const world::model::Chain& chain,
                            const Eigen::VectorXd& q, int first_carried_module, double margin_m) {
  // Every link with a box, in chain order (consecutive links are joined:
  // by a joint, or across a latched dock, and do not collide).
  struct Link {
    Obb box;
    int module, index;
  };
  std::vector<Link> links;
  int index = 0;
  for (int m = 0; m < static_cast<int>(chain.modules.size()); ++m) {
    const auto& ls = chain.modules[static_cast<std::size_t>(m)].links;
    for (int l = 0; l < static_cast<int>(ls.size()); ++l, ++index) {
      const auto& link = ls[static_cast<std::size_t>(l)];
      if (link.box_size_m.isZero()) continue;
      links.push_back(
          {{kin.frame(q, kin.link_ref(m, l)) * link.box_center, link.box_size_m / 2}, m, index});
    }
  }
  int contacts = 0;
  for (const Link& c : links) {
    if (c.module < first_carried_module) continue;
    for (const Link& a : links) {
      if (a.module >= first_carried_module) break;
      if (std::abs(a.index - c.index) <= 1) continue;
      if (boxes_overlap(a.box, c.box, margin_m)) ++contacts;
    }
  }
  return contacts;
}

Eigen::VectorXd gravity_torques(const ChainKinematics& kin, const world::model::Chain& chain,
                                const Eigen::VectorXd& q, double g_m_s2) {
  const int n = kin.dof();
  // Every link's mass and centre of mass (arm-base frame), and the joint it
  // moves with (links move with every joint up to theirs).
  std::vector<double> mass;
  std::vector<Eigen::Vector3d> com;
  std::vector<int> on_joint;
  for (int m = 0; m < static_cast<int>(chain.modules.size()); ++m) {
    const auto& links = chain.modules[static_cast<std::size_t>(m)].links;
    for (int l = 0; l < static_cast<int>(links.size()); ++l) {
      const auto& link = links[static_cast<std::size_t>(l)];
      if (link.mass_kg <= 0) continue;
      const FrameRef ref = kin.link_ref(m, l);
      mass.push_back(link.mass_kg);
      com.push_back(kin.frame(q, ref) * link.com);
      on_joint.push_back(ref.joint);
    }
  }
  const Eigen::Vector3d g(0, 0, -g_m_s2);
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(n);
  for (int k = 0; k < n; ++k) {
    // The canonical frame of joint k (turns about its z), not joint_ref's
    // model frame (whose axis is the JointSpec's).
    const Pose jf = kin.frame(q, FrameRef{k, Pose::Identity()});
    const Eigen::Vector3d axis = jf.linear().col(2);
    Eigen::Vector3d moment = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < mass.size(); ++i)
      if (on_joint[i] >= k) moment += (com[i] - jf.translation()).cross(mass[i] * g);
    tau[k] = axis.dot(moment);
  }
  return tau;
}

double gravity_torque_ratio(const ChainKinematics& kin, const world::model::Chain& chain,
                            const Eigen::VectorXd& q) {
  const Eigen::VectorXd tau = gravity_torques(kin, chain, q);
  double worst = 0;
  int k = 0;
  for (const auto& m : chain.modules)
    for (const auto& j : m.joints) {
      worst = std::max(worst, std::abs(tau[k]) / j.max_torque_nm);
      ++k;
    }
  return worst;
}

Eigen::Vector2d box_z_range(const ChainKinematics& kin, const world::model::Chain& chain,
                            const Eigen::VectorXd& q, int first_module) {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (int m = std::max(0, first_module); m < static_cast<int>(chain.modules.size()); ++m) {
    const auto& links = chain.modules[static_cast<std::size_t>(m)].links;
    for (int l = 0; l < static_cast<int>(links.size()); ++l) {
      const auto& link = links[static_cast<std::size_t>(l)];
      if (link.box_size_m.isZero()) continue;
      const Pose box = kin.frame(q, kin.link_ref(m, l)) * link.box_center;
      const double half = box.linear().row(2).cwiseAbs().dot(link.box_size_m / 2);
      lo = std::min(lo, box.translation().z() - half);
      hi = std::max(hi, box.translation().z() + half);
    }
  }
  return {lo, hi};
}

std::optional<ReachPath> plan_reach_path(const ChainKinematics& kin,
                                         const world::model::Chain& chain, plan::IkSolver& solver,
                                         const Pose& reach, const Eigen::VectorXd& q_now,
                                         const ReachPathOptions& o, std::string* why_not,
                                         const std::vector<Eigen::VectorXd>& preferred) {
  const auto say = [&](const std::string& s) {
    if (why_not) *why_not = s;
    return std::nullopt;
  };
  const double floor_z = box_z_range(kin, chain, q_now).x() - o.floor_margin_m;
  const double bar_z = -o.bar_clearance_m;
  const double start_top = box_z_range(kin, chain, q_now, 1).y();
  // Starts: the current joints, then a seeded set inside the limits.
  std::vector<Eigen::VectorXd> starts{q_now};
  std::mt19937_64 rng(o.seed);
  for (int i = 0; i < o.seeds; ++i) {
    Eigen::VectorXd s(kin.dof());
    for (int k = 0; k < kin.dof(); ++k)
      s[k] = kin.lower()[k] + unit_draw(rng) * (kin.upper()[k] - kin.lower()[k]);
    starts.push_back(s);
  }
  std::optional<ReachPath> best;
  double best_cost = std::numeric_limits<double>::infinity();
  int reached = 0, at_limit = 0, heavy = 0, low = 0, high = 0, touching = 0;
  // Contacts of the carried modules' boxes with the arm's at the start (a
  // move may not add one).
  const auto contacts = [&](const Eigen::VectorXd& w) {
    return o.first_carried_module < 0
               ? 0
               : carried_module_contacts(kin, chain, w, o.first_carried_module, o.self_clearance_m);
  };
  const int start_contacts = contacts(q_now);
  // The joints either side of a carried module's latched dock, and how far
  // each turns alone from straight before a box of one module meets the
  // other's: a waypoint may not turn one further than that, or than it is
  // at the start (a box the move starts against is not pressed harder).
  std::vector<LatchJoint> latch;
  const int fc = o.first_carried_module;
  if (fc > 0 && fc < static_cast<int>(chain.modules.size()))
    for (const int jk : {kin.module_first_joint(fc) - 1, kin.module_first_joint(fc)}) {
      LatchJoint l{jk, 0, 0};
      const double step = 0.5 * M_PI / 180;
      for (const double sign : {1.0, -1.0}) {
        const double stop = sign > 0 ? kin.upper()[jk] : -kin.lower()[jk];
        Eigen::VectorXd probe = Eigen::VectorXd::Zero(kin.dof());
        double free = 0;
        while (free + step < stop) {
          probe[jk] = sign * (free + step);
          if (carried_module_contacts(kin, chain, probe, fc, o.self_clearance_m) > 0) break;
          free += step;
        }
        (sign > 0 ? l.free_hi_rad : l.free_lo_rad) = sign * free;
      }
      latch.push_back(l);
    }
  const auto presses_latch = [&](const Eigen::VectorXd& w) {
    for (const LatchJoint& l : latch)
      if (w[l.joint] > std::max(l.free_hi_rad, q_now[l.joint]) + 1e-9 ||
          w[l.joint] < std::min(l.free_lo_rad, q_now[l.joint]) - 1e-9)
        return true;
    return false;
  };
  // Every waypoint under the load margin, above the floor, under the bar.
  const auto keeps_limits = [&](const std::vector<Eigen::VectorXd>& line, double* ratio) {
    *ratio = 0;
    for (const auto& w : line) {
      const double tr = gravity_torque_ratio(kin, chain, w);
      *ratio = std::max(*ratio, tr);
      if (tr > o.torque_margin) {
        ++heavy;
        return false;
      }
      if (box_z_range(kin, chain, w).x() < floor_z) {
        ++low;
        return false;
      }
      // Past the first module, nothing may rise to the bar (unless it was
      // already that high at the start, which it cannot get out of then).
      if (box_z_range(kin, chain, w, 1).y() > std::max(bar_z, start_top)) {
        ++high;
        return false;
      }
      if (presses_latch(w) || contacts(w) > start_contacts) {
        ++touching;
        return false;
      }
    }
    return true;
  };
  // A searched goal also keeps clear of the joints' hard stops (a joint
  // held at its stop lags its reference there); the proposed move is taken
  // as it is in that respect.
  const auto wrap_clear = [&](const Eigen::VectorXd& q, bool searched) {
    for (int k = 0; k < kin.dof(); ++k) {
      const double lo = kin.lower()[k], hi = kin.upper()[k];
      if (searched && (q[k] < lo + o.limit_margin_rad || q[k] > hi - o.limit_margin_rad))
        return false;
      if (hi - lo > 2 * M_PI - 1e-6 && std::abs(q[k]) > M_PI - o.wrap_margin_rad) return false;
    }
    return true;
  };
  if (!preferred.empty()) {
    double ratio = 0;
    const plan::IkResult r = solver.solve(reach, preferred.back());
    if (wrap_clear(preferred.back(), false) && keeps_limits(preferred, &ratio)) {
      ReachPath p;
      p.waypoints = preferred;
      p.proposed = true;
      p.goal = preferred.back();
      p.position_error_m = r.position_error_m;
      p.rotation_error_rad = r.rotation_error_rad;
      p.worst_torque_ratio = ratio;
      p.speed_rad_s = o.speed_rad_s;  // as the move always went
      return p;
    }
  }
  double best_miss_m = std::numeric_limits<double>::infinity();
  // The searched goals come from the chain with its joint ranges narrowed
  // to what a goal may use (clear of the hard stops and a roll's wrap, and
  // the joints either side of a carried module's latched dock only as far
  // as its boxes stay clear of the arm's), so that the solver's goals are
  // usable ones rather than ones at a stop.
  world::model::Chain narrowed = chain;
  {
    for (auto& m : narrowed.modules)
      for (auto& j : m.joints) {
        const bool full_turn = j.upper_rad - j.lower_rad > 2 * M_PI - 1e-6;
        j.lower_rad += o.limit_margin_rad;
        j.upper_rad -= o.limit_margin_rad;
        if (full_turn) {
          j.lower_rad = std::max(j.lower_rad, -M_PI + o.wrap_margin_rad);
          j.upper_rad = std::min(j.upper_rad, M_PI - o.wrap_margin_rad);
        }
      }
  }
  {
    int k = 0;
    for (auto& m : narrowed.modules)
      for (auto& j : m.joints) {
        for (const LatchJoint& l : latch)
          if (l.joint == k) {
            j.lower_rad = std::max(j.lower_rad, l.free_lo_rad);
            j.upper_rad = std::min(j.upper_rad, l.free_hi_rad);
          }
        ++k;
      }
  }
  const ChainKinematics narrowed_kin(narrowed);
  const std::unique_ptr<plan::IkSolver> goal_solver = plan::make_ik_solver("fast", narrowed_kin);
  for (const auto& s : starts) {
    const plan::IkResult r = goal_solver->solve(reach, narrowed_kin.clamped(s));
    best_miss_m = std::min(best_miss_m, r.position_error_m);
    if (r.position_error_m > o.max_position_error_m || r.rotation_error_rad > o.max_angle_error_rad)
      continue;
    ++reached;
    if (!wrap_clear(r.q, true)) {
      ++at_limit;
      continue;
    }
    const double cost = (r.q - q_now).cwiseAbs().maxCoeff();
    if (cost >= best_cost) continue;
    std::vector<Eigen::VectorXd> line = joint_line(q_now, r.q, o.step_rad);
    double ratio = 0;
    const bool ok = keeps_limits(line, &ratio);
    if (!ok) continue;
    best_cost = cost;
    ReachPath p;
    p.waypoints = std::move(line);
    p.goal = r.q;
    p.position_error_m = r.position_error_m;
    p.rotation_error_rad = r.rotation_error_rad;
    p.worst_torque_ratio = ratio;
    p.speed_rad_s = ratio > o.slow_torque_ratio ? o.speed_rad_s / 2 : o.speed_rad_s;
    best = std::move(p);
  }
  if (best) return best;
  if (reached == 0)
    return say(fmt::format("the {}-DOF arm cannot reach the pose ({:.1f} mm off at best)",
                           kin.dof(), best_miss_m * 1000));
  return say(fmt::format(
      "the {}-DOF arm reaches the pose in {} of {} solves, but no move there keeps within the "
      "limits ({} at a joint limit or a roll's wrap, {} over {:.0f} % of a joint's torque limit "
      "under the load, {} below the floor, {} up to the bar, {} into the arm's own modules)",
      kin.dof(), reached, starts.size(), at_limit, heavy, o.torque_margin * 100, low, high,
      touching));
}

}  // namespace dock6d::skills::docking
