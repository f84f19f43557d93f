// Aggregation (see sim_world_impl.hpp): the latched target module becomes
// part of the arm, one body per link with hinge servos, and the chain grows
// by it. Also the totals about the pivot that the rig tests check.
#include "world/sim/sim_world_impl.hpp"

namespace dock6d::world::sim {

using namespace detail;

bool SimWorld::Impl::aggregate(std::string* why_not) {
  if (!latch_joint) {
    if (why_not) *why_not = "nothing is latched at the end dock";
    return false;
  }
  if (aggregated) {
    if (why_not) *why_not = "the latched module is already aggregated";
    return false;
  }
  const auto& mod = opt.target_module.module;
  dBodyID old = bodies[static_cast<std::size_t>(target_body)];
  const Vec3 v(dBodyGetLinearVel(old)[0], dBodyGetLinearVel(old)[1], dBodyGetLinearVel(old)[2]);
  const Vec3 w(dBodyGetAngularVel(old)[0], dBodyGetAngularVel(old)[1], dBodyGetAngularVel(old)[2]);
  const Vec3 c = body_pose(old).translation();
  std::vector<Iso> frames;
  for (const auto& l : target_links) frames.push_back(link_pose(l));
  dJointDestroy(latch_joint);
  latch_joint = nullptr;
  for (auto& l : target_links)
    if (l.geom) dGeomDestroy(l.geom);
  dBodyDestroy(old);
  split_target_into_links(frames, v, w, c);
  attach_latch(bodies[static_cast<std::size_t>(target_links[0].body)]);
  for (std::size_t k = 0; k < mod.joints.size(); ++k) {
    const Iso jf = frames[k + 1];
    ServoJoint sj;
    sj.spec = mod.joints[k];
    sj.joint = make_servo(bodies[static_cast<std::size_t>(target_links[k + 1].body)],
                          bodies[static_cast<std::size_t>(target_links[k].body)], jf.translation(),
                          jf.linear() * mod.joints[k].axis, sj.spec);
    sj.speed = sj.spec.max_speed_rad_s;
    joints.push_back(sj);
  }
  // The camera stays bolted to the arm's own end module: pin it there
  // before the chain grows past it.
  chain.camera_module = chain.camera_module_index();
  chain.append(mod, model::mated_connection(latch_turn));
  target_body = -1;
  aggregated = true;
  if (!waiting.empty()) carry_aggregated_module();
  return true;
}

// A several-target world: the module just aggregated becomes a carried part
// of the arm (its links collide as the arm's: not with the arm, but with the
// table and the next target, and its last link carries the end dock), and
// the first waiting target becomes the current one.
void SimWorld::Impl::carry_aggregated_module() {
  for (const auto& l : target_links) {
    set_geom_kind(l, Kind::kArm, kCarriedLink + static_cast<int>(carried_links.size()));
    carried_links.push_back(l);
  }
  contact_end_link = kCarriedLink + static_cast<int>(carried_links.size()) - 1;
  carried_latches.push_back(latch_joint);
  latch_joint = nullptr;
  target_links.clear();
  target_body = -1;
  aggregated = false;
  WaitingTarget next = std::move(waiting.front());
  waiting.erase(waiting.begin());
  for (std::size_t k = 0; k < next.links.size(); ++k)
    set_geom_kind(next.links[k], Kind::kTarget, static_cast<int>(k));
  target_links = std::move(next.links);
  target_body = next.body;
  target_tag_id = next.tag_id;
  target_on_wedge = next.on_wedge;
  resting_normal = next.resting_normal;
  target_touches_support = true;
  target_touches_table = !target_on_wedge;
}

// One body per target link at `frames`, moving with the rigid body they
// were (velocity v, angular velocity w about its centre c); the old body's
// slot keeps link 0.
void SimWorld::Impl::split_target_into_links(const std::vector<Iso>& frames, const Vec3& v,
                                             const Vec3& w, const Vec3& c) {
  const auto& mod = opt.target_module.module;
  for (std::size_t k = 0; k < mod.links.size(); ++k) {
    dBodyID b = make_body(world.get(), {link_mass(mod.links[k], frames[k])});
    const Vec3 p = body_pose(b).translation();
    const Vec3 vk = v + w.cross(p - c);
    dBodySetLinearVel(b, vk.x(), vk.y(), vk.z());
    dBodySetAngularVel(b, w.x(), w.y(), w.z());
    int index;
    if (k == 0) {
      bodies[static_cast<std::size_t>(target_body)] = b;
      index = target_body;
    } else {
      bodies.push_back(b);
      index = static_cast<int>(bodies.size()) - 1;
    }
    target_links[k].body = index;
    target_links[k].link_in_body = body_pose(b).inverse() * frames[k];
    target_links[k].geom =
        add_box_geom(b, mod.links[k], frames[k], Kind::kTarget, static_cast<int>(k));
  }
}

bool SimWorld::Impl::on_rig(dBodyID b) const {
  for (const auto& w : waiting)
    if (bodies[static_cast<std::size_t>(w.body)] == b) return false;
  if (latch_joint) return true;
  for (const auto& l : target_links)
    if (bodies[static_cast<std::size_t>(l.body)] == b) return false;
  return true;
}

namespace {

// A body's mass and pose, and its inertia about its centre of mass in table
// axes (ODE keeps it in body axes, 3x4).
struct BodyMass {
  double mass = 0;
  Iso pose;
  Mat3 inertia;
};

BodyMass body_mass(dBodyID b) {
  dMass m;
  dBodyGetMass(b, &m);
  BodyMass out;
  out.mass = m.mass;
  out.pose = body_pose(b);
  Mat3 ib;
  ib << m.I[0], m.I[1], m.I[2], m.I[4], m.I[5], m.I[6], m.I[8], m.I[9], m.I[10];
  out.inertia = out.pose.linear() * ib * out.pose.linear().transpose();
  return out;
}

}  // namespace

double SimWorld::Impl::inertia_about_pivot() const {
  double izz = 0;
  for (dBodyID b : bodies) {
    if (!on_rig(b)) continue;
    const BodyMass m = body_mass(b);
    const Vec3 d = m.pose.translation();
    izz += m.inertia(2, 2) + m.mass * (d.x() * d.x() + d.y() * d.y());
  }
  return izz;
}

double SimWorld::Impl::angular_momentum_about_pivot() const {
  double lz = 0;
  for (dBodyID b : bodies) {
    const BodyMass m = body_mass(b);
    const Iso& p = m.pose;
    const Mat3& iw = m.inertia;
    const Vec3 w(dBodyGetAngularVel(b)[0], dBodyGetAngularVel(b)[1], dBodyGetAngularVel(b)[2]);
    const Vec3 v(dBodyGetLinearVel(b)[0], dBodyGetLinearVel(b)[1], dBodyGetLinearVel(b)[2]);
    const Vec3 r = p.translation() - Vec3(0, 0, opt.pivot.height_m);
    lz += (iw * w).z() + m.mass * r.cross(v).z();
  }
  return lz;
}

bool SimWorld::aggregate_latched_module(std::string* why_not) { return impl_->aggregate(why_not); }

double SimWorld::angular_momentum_about_pivot() const {
  return impl_->angular_momentum_about_pivot();
}

double SimWorld::inertia_about_pivot() const { return impl_->inertia_about_pivot(); }

}  // namespace dock6d::world::sim
