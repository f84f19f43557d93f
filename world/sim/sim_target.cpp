// Target C (see sim_world_impl.hpp): one rigid body lying on the table or on
// a wedge, its dock A facing up, until it is aggregated (sim_aggregate.cpp).
#include <algorithm>

#include "world/sim/sim_world_impl.hpp"

namespace dock6d::world::sim {

using namespace detail;

void SimWorld::Impl::build_target(std::mt19937_64& rng) {
  target_tag_id = opt.target_module.tag_id;
  target_on_wedge = opt.target.on_wedge;
  target_body = build_target_body(opt.target, rng, Kind::kTarget, target_links);
  // The other targets of a several-target world, in list order, after the
  // first (a one-target world builds exactly what it always did).
  for (const TargetEntry& e : opt.more_targets) {
    WaitingTarget w;
    w.tag_id = e.tag_id;
    w.body = build_target_body(e.placement, rng, Kind::kWaiting, w.links);
    waiting.push_back(std::move(w));
  }
  contact_end_link = end_link;
}

int SimWorld::Impl::build_target_body(const TargetPlacement& T, std::mt19937_64& rng, Kind kind,
                                      std::vector<LinkRef>& links) {
  const auto& mod = opt.target_module.module;
  // The target's bottom-face centre, z up out of the support.
  Iso place = T.on_wedge ? build_wedge() : rpy_pose(T.position_m, T.rpy_deg);
  if (opt.noise.target_placement_sigma_m > 0) {
    std::normal_distribution<double> n(0, opt.noise.target_placement_sigma_m);
    const Vec3 d = place.linear() * Vec3(n(rng), n(rng), 0);
    place.translation() += d;
  }
  if (kind == Kind::kTarget) resting_normal = place.linear().col(2);
  // Dock B stands on the support (its z points into it), dock A faces up.
  Iso dock_b_in_a = Iso::Identity();
  module_link_frames(mod, Iso::Identity(), nullptr, &dock_b_in_a);
  Iso dock_b = place;
  dock_b.linear() = place.linear() * Eigen::AngleAxisd(M_PI, Vec3::UnitX()).toRotationMatrix();
  const Iso dock_a = dock_b * dock_b_in_a.inverse();
  const auto frames = module_link_frames(mod, dock_a, nullptr, nullptr);
  std::vector<MassPart> parts;
  for (std::size_t k = 0; k < mod.links.size(); ++k)
    parts.push_back(link_mass(mod.links[k], frames[k]));
  bodies.push_back(make_body(world.get(), parts));
  const int body = static_cast<int>(bodies.size()) - 1;
  // A target at rest on its support sleeps (ODE auto-disable): it costs
  // nothing until something touches or pushes it, which wakes it.
  dBodySetAutoDisableFlag(bodies.back(), 1);
  const Iso bp = body_pose(bodies.back());
  links.resize(mod.links.size());
  for (std::size_t k = 0; k < mod.links.size(); ++k) {
    links[k].body = body;
    links[k].link_in_body = bp.inverse() * frames[k];
    links[k].spec = mod.links[k];
    links[k].geom = add_box_geom(bodies.back(), mod.links[k], frames[k], kind, static_cast<int>(k));
  }
  return body;
}

void SimWorld::Impl::set_geom_kind(const LinkRef& l, Kind kind, int link) {
  if (!l.geom) return;
  auto* info = static_cast<GeomInfo*>(dGeomGetData(l.geom));
  info->kind = kind;
  info->link = link;
}

void SimWorld::Impl::swap_current_target(std::size_t i) {
  WaitingTarget& w = waiting[i];
  for (std::size_t k = 0; k < target_links.size(); ++k)
    set_geom_kind(target_links[k], Kind::kWaiting, static_cast<int>(k));
  for (std::size_t k = 0; k < w.links.size(); ++k)
    set_geom_kind(w.links[k], Kind::kTarget, static_cast<int>(k));
  std::swap(target_links, w.links);
  std::swap(target_body, w.body);
  std::swap(target_tag_id, w.tag_id);
  std::swap(target_on_wedge, w.on_wedge);
  std::swap(resting_normal, w.resting_normal);
  // A waiting target rests where it stands (its contacts are not counted
  // while it waits).
  target_touches_support = true;
  target_touches_table = !target_on_wedge;
}

SimWorld::Impl::Iso SimWorld::Impl::build_wedge() {
  const auto& T = opt.target;
  const double a = T.wedge_angle_deg * kDeg;
  const double L = T.wedge_footprint_m.x(), W = T.wedge_footprint_m.y();
  const double h = L * std::tan(a);
  const Iso wf = translation(T.position_m) * rot_z(T.rpy_deg.z() * kDeg);
  wedge_vertices = {wf * Vec3(-L / 2, -W / 2, 0), wf * Vec3(L / 2, -W / 2, 0),
                    wf * Vec3(L / 2, W / 2, 0),   wf * Vec3(-L / 2, W / 2, 0),
                    wf * Vec3(L / 2, -W / 2, h),  wf * Vec3(L / 2, W / 2, h)};
  Iso slope = wf * translation(Vec3(0, 0, h / 2));
  slope.linear() = slope.linear() * Eigen::AngleAxisd(-a, Vec3::UnitY()).toRotationMatrix();
  const double thick = 0.05;
  const Iso box = slope * translation(Vec3(0, 0, -thick / 2));
  wedge_geom = dCreateBox(space.get(), L / std::cos(a), W, thick);
  dGeomSetPosition(wedge_geom, box.translation().x(), box.translation().y(), box.translation().z());
  dMatrix3 r;
  to_ode(box.linear(), r);
  dGeomSetRotation(wedge_geom, r);
  geom_infos.push_back({Kind::kWedge, -1});
  dGeomSetData(wedge_geom, &geom_infos.back());
  return slope;
}

SimWorld::Impl::Iso SimWorld::Impl::link_pose(const LinkRef& l) const {
  return body_pose(bodies[static_cast<std::size_t>(l.body)]) * l.link_in_body;
}

SimWorld::Impl::Iso SimWorld::Impl::target_dock() const { return link_pose(target_links[0]); }

double SimWorld::Impl::target_lowest_z() const {
  double zmin = 1e9;
  for (const auto& l : target_links) {
    const Iso b = link_pose(l) * l.spec.box_center;
    const Vec3 h = 0.5 * l.spec.box_size_m;
    for (int i = 0; i < 8; ++i) {
      const Vec3 c((i & 4) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 1) ? h.z() : -h.z());
      zmin = std::min(zmin, (b * c).z());
    }
  }
  return zmin;
}

}  // namespace dock6d::world::sim
