// Contacts, the SINGO capture envelope and the latch (see sim_world_impl.hpp).
// The latch checks the envelope and recent contact of the end plate with
// the target's top plate, then joins them with a fixed joint where they are.
#include <fmt/format.h>

#include <algorithm>

#include "world/sim/sim_world_impl.hpp"

namespace dock6d::world::sim {

using namespace detail;

void SimWorld::Impl::near_callback(void* data, dGeomID a, dGeomID b) {
  static_cast<Impl*>(data)->collide(a, b);
}

void SimWorld::Impl::collide(dGeomID a, dGeomID b) {
  const dBodyID ba = dGeomGetBody(a), bb = dGeomGetBody(b);
  if (!ba && !bb) return;
  if (ba && bb && dAreConnected(ba, bb)) return;
  const auto* ia = static_cast<const GeomInfo*>(dGeomGetData(a));
  const auto* ib = static_cast<const GeomInfo*>(dGeomGetData(b));
  if (!ia || !ib) return;
  if (ia->kind == ib->kind) return;  // no arm-arm or target-target contacts
  const auto pair = [&](Kind x, Kind y) {
    return (ia->kind == x && ib->kind == y) || (ia->kind == y && ib->kind == x);
  };
  double mu = 0.5;
  const double mt = opt.target_module.friction, mtab = opt.table.friction,
               ma = opt.arm.self_friction;
  if (pair(Kind::kTarget, Kind::kTable) || pair(Kind::kTarget, Kind::kWedge) ||
      pair(Kind::kWaiting, Kind::kTable) || pair(Kind::kWaiting, Kind::kWedge))
    mu = std::sqrt(mt * mtab);
  else if (pair(Kind::kArm, Kind::kTarget) || pair(Kind::kArm, Kind::kWaiting))
    mu = std::sqrt(ma * mt);
  else if (pair(Kind::kTarget, Kind::kWaiting))
    mu = mt;
  else
    mu = std::sqrt(ma * mtab);
  const int max_c = opt.physics.max_contacts_per_pair;
  dContactGeom cg[32];
  int n = dCollide(a, b, max_c, cg, sizeof(dContactGeom));
  dBodyID b1 = ba, b2 = bb;
  if (n <= 0) {
    // ODE's box-box test can miss a face-on-face contact in one argument
    // order when the rotations carry round-off (1e-16) entries (a target
    // resting on a wedge falls through it); the other order finds it.
    n = dCollide(b, a, max_c, cg, sizeof(dContactGeom));
    std::swap(b1, b2);
  }
  if (n <= 0) return;
  const GeomInfo* arm = ia->kind == Kind::kArm ? ia : (ib->kind == Kind::kArm ? ib : nullptr);
  const GeomInfo* tgt = ia->kind == Kind::kTarget ? ia : (ib->kind == Kind::kTarget ? ib : nullptr);
  const GeomInfo* waits =
      ia->kind == Kind::kWaiting ? ia : (ib->kind == Kind::kWaiting ? ib : nullptr);
  if (arm && arm->link == contact_end_link) {
    any_end_contact = true;
    // A waiting target's dock counts too: the latch takes the target at the end dock.
    if ((tgt && tgt->link == 0) || (waits && waits->link == 0)) any_dock_contact = true;
  }
  if (tgt && (pair(Kind::kTarget, Kind::kTable) || pair(Kind::kTarget, Kind::kWedge))) {
    target_touches_support = true;
    if (pair(Kind::kTarget, Kind::kTable)) target_touches_table = true;
  }
  for (int i = 0; i < n; ++i) {
    dContact c{};
    c.surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
    c.surface.mu = mu;
    c.surface.soft_erp = opt.physics.contact_soft_erp;
    c.surface.soft_cfm = opt.physics.contact_soft_cfm;
    c.geom = cg[i];
    dJointID j = dJointCreateContact(world.get(), contact_group.get(), &c);
    dJointAttach(j, b1, b2);
  }
}

std::string SimWorld::Impl::envelope_violation(double* turn) const {
  const Iso rel = end_dock().inverse() * target_dock();
  const Vec3 p = rel.translation();
  const auto& E = opt.dock;
  const double lateral = std::hypot(p.x(), p.y());
  const double axial = p.z();
  const Vec3 zt = rel.linear().col(2);
  const double tilt = std::acos(std::clamp(-zt.z(), -1.0, 1.0));
  const Vec3 xt = rel.linear().col(0);
  // Mated with turn t: x_t = (cos t, -sin t, 0) in the end dock frame.
  const double twist = std::atan2(-xt.y(), xt.x());
  const double sym = E.symmetry_deg * kDeg;
  const double nearest = std::round(twist / sym) * sym;
  const double twist_err = std::abs(twist - nearest);
  if (turn) *turn = nearest;
  std::string why;
  const auto add = [&](const std::string& s) { why += (why.empty() ? "" : "; ") + s; };
  if (lateral > E.lateral_m)
    add(fmt::format("lateral offset {:.1f} mm exceeds {:.1f} mm", lateral * 1e3,
                    E.lateral_m * 1e3));
  if (std::abs(axial) > E.axial_m)
    add(fmt::format("axial gap {:.1f} mm exceeds {:.1f} mm", axial * 1e3, E.axial_m * 1e3));
  if (tilt > E.angular_deg * kDeg)
    add(fmt::format("tilt {:.1f} deg exceeds {:.1f} deg", tilt / kDeg, E.angular_deg));
  if (twist_err > E.twist_deg * kDeg)
    add(fmt::format("twist {:.1f} deg exceeds {:.1f} deg", twist_err / kDeg, E.twist_deg));
  return why;
}

// A contact counts for 10 steps after it was seen.
bool SimWorld::Impl::recent(std::uint64_t step_mark) const {
  return step_mark > 0 && steps - step_mark < 10;
}

void SimWorld::Impl::latch(bool on) {
  if (!on) {
    if (aggregated) {
      dock_message = "the latched module is aggregated into the arm; it is not released";
      return;
    }
    if (latch_joint) {
      dJointDestroy(latch_joint);
      latch_joint = nullptr;
      dBodySetAutoDisableFlag(bodies[static_cast<std::size_t>(target_links[0].body)], 1);
    }
    dock_message.clear();
    return;
  }
  if (latch_joint) {
    dock_message.clear();
    return;
  }
  if (!waiting.empty()) {
    // Several targets: the one whose dock is nearest the end dock is the one to latch.
    const Vec3 at = end_dock().translation();
    double best = target_links.empty() ? 1e9 : (target_dock().translation() - at).norm();
    std::size_t pick = waiting.size();
    for (std::size_t i = 0; i < waiting.size(); ++i) {
      const double d = (link_pose(waiting[i].links[0]).translation() - at).norm();
      if (d < best) {
        best = d;
        pick = i;
      }
    }
    if (pick < waiting.size()) swap_current_target(pick);
  }
  const std::string why = envelope_violation(&latch_turn);
  if (!why.empty()) {
    dock_message = "latch failed: outside the capture envelope: " + why;
    return;
  }
  if (!recent(last_dock_contact_step)) {
    dock_message = "latch failed: the docks are not in contact";
    return;
  }
  dBodyID target = bodies[static_cast<std::size_t>(target_links[0].body)];
  if (build_truth.has_errors) {
    // A new connection, a new build error: the latch seats the module off
    // where it stood by an error drawn now (in the end dock frame).
    const Iso e =
        draw_pose_error(build_rng, opt.noise.build_connection_deg, opt.noise.build_connection_m);
    build_truth.latch_errors.push_back(e);
    const Iso d = end_dock();
    const Iso p = d * e * d.inverse() * body_pose(target);
    dBodySetPosition(target, p.translation().x(), p.translation().y(), p.translation().z());
    dMatrix3 r;
    to_ode(p.linear(), r);
    dBodySetRotation(target, r);
  }
  dBodyEnable(target);
  dBodySetAutoDisableFlag(target, 0);  // held by the arm: never asleep
  attach_latch(target);
  dock_message.clear();
}

// The latch: a fixed joint from the arm's end body to `target`, at their
// current relative pose (the residual misalignment stays).
void SimWorld::Impl::attach_latch(dBodyID target) {
  latch_joint = dJointCreateFixed(world.get(), nullptr);
  dJointAttach(latch_joint, end_body(), target);
  dJointSetFixed(latch_joint);
}

dBodyID SimWorld::Impl::end_body() const {
  const LinkRef& l =
      carried_links.empty() ? arm_links[static_cast<std::size_t>(end_link)] : carried_links.back();
  return bodies[static_cast<std::size_t>(l.body)];
}

void SimWorld::command_latch(bool latch) { impl_->latch(latch); }

DockStatus SimWorld::dock_status() const {
  DockStatus s;
  s.latched = impl_->latch_joint != nullptr;
  s.contact = s.latched || impl_->recent(impl_->last_end_contact_step);
  s.message = impl_->dock_message;
  return s;
}

}  // namespace dock6d::world::sim
