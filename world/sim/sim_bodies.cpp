// Building the ODE world (see sim_world_impl.hpp). Bodies: the rig (bar +
// system A's module + the arm's first plate), the reaction wheel, one body
// per moving arm segment (a link, merged with the next module's plate where
// two modules are bolted dock to dock), and the target (sim_target.cpp).
// Creation order is fixed: build() is the order.
#include <algorithm>
#include <stdexcept>

#include "world/sim/sim_world_impl.hpp"

namespace dock6d::world::sim {
namespace detail {

Iso rpy_pose(const Vec3& xyz, const Vec3& rpy_deg) {
  Iso p = Iso::Identity();
  p.translation() = xyz;
  p.linear() = (Eigen::AngleAxisd(rpy_deg.z() * kDeg, Vec3::UnitZ()) *
                Eigen::AngleAxisd(rpy_deg.y() * kDeg, Vec3::UnitY()) *
                Eigen::AngleAxisd(rpy_deg.x() * kDeg, Vec3::UnitX()))
                   .toRotationMatrix();
  return p;
}

Mat3 box_inertia(double m, const Vec3& s) {
  return Eigen::DiagonalMatrix<double, 3>(m / 12 * (s.y() * s.y() + s.z() * s.z()),
                                          m / 12 * (s.x() * s.x() + s.z() * s.z()),
                                          m / 12 * (s.x() * s.x() + s.y() * s.y()))
      .toDenseMatrix();
}

Iso body_pose(dBodyID b) {
  const dReal* p = dBodyGetPosition(b);
  const dReal* r = dBodyGetRotation(b);  // 3x4 row-major
  Iso t = Iso::Identity();
  t.translation() = Vec3(p[0], p[1], p[2]);
  Mat3 m;
  m << r[0], r[1], r[2], r[4], r[5], r[6], r[8], r[9], r[10];
  t.linear() = m;
  return t;
}

void to_ode(const Mat3& m, dMatrix3 r) {
  for (int i = 0; i < 3; ++i) {
    // Round-off entries (cos of pi and the like) become exact zeros: ODE's
    // box-box test is fragile with nearly parallel axes.
    for (int j = 0; j < 3; ++j) r[i * 4 + j] = std::abs(m(i, j)) < 1e-12 ? 0.0 : m(i, j);
    r[i * 4 + 3] = 0;
  }
}

dBodyID make_body(dWorldID world, const std::vector<MassPart>& parts) {
  double m = 0;
  Vec3 c = Vec3::Zero();
  for (const auto& p : parts) {
    m += p.mass;
    c += p.mass * (p.frame * p.com);
  }
  if (!(m > 0)) throw std::invalid_argument("a simulated body has no mass");
  c /= m;
  Mat3 inertia = Mat3::Zero();
  for (const auto& p : parts) {
    const Mat3 r = p.frame.linear();
    const Vec3 d = p.frame * p.com - c;
    inertia += r * p.inertia * r.transpose() +
               p.mass * (d.squaredNorm() * Mat3::Identity() - d * d.transpose());
  }
  // A point-like part set would give a singular tensor; keep ODE's check happy.
  inertia += 1e-9 * Mat3::Identity();
  dBodyID b = dBodyCreate(world);
  dMass mass;
  dMassSetParameters(&mass, m, 0, 0, 0, inertia(0, 0), inertia(1, 1), inertia(2, 2), inertia(0, 1),
                     inertia(0, 2), inertia(1, 2));
  dBodySetMass(b, &mass);
  dBodySetPosition(b, c.x(), c.y(), c.z());
  return b;
}

MassPart link_mass(const model::LinkSpec& link, const Iso& frame) {
  MassPart p;
  p.frame = frame;
  p.mass = link.mass_kg;
  p.com = link.com;
  p.inertia = link.inertia;
  return p;
}

}  // namespace detail

using namespace detail;

namespace {
// Everything is built at rig angle 0 and joint angles 0, where every hinge
// reads zero, and then moved to the start configuration.
constexpr double kBuildAngle = 0.0;
}  // namespace

void SimWorld::Impl::build() {
  create_ode_world();
  draw_build();
  SetupDraws draws{std::mt19937_64(splitmix(opt.seed ^ 0x5e7u))};
  draw_table_and_friction(draws);
  table_geom = dCreatePlane(space.get(), 0, 0, 1, 0);
  geom_infos.push_back({Kind::kTable, -1});
  dGeomSetData(table_geom, &geom_infos.back());

  const ArmLayout arm = lay_out_arm();
  const dBodyID rig = build_rig(arm);
  const dBodyID wheel = build_wheel();
  build_arm_segments(arm);
  build_pivot_and_wheel_joints(rig, wheel);
  build_arm_joints(arm);
  move_to_start_configuration();
  build_target(draws.rng);
  build_camera(draws);
}

void SimWorld::Impl::create_ode_world() {
  const auto& P = opt.physics;
  world.reset(dWorldCreate());
  space.reset(dSimpleSpaceCreate(nullptr));
  contact_group.reset(dJointGroupCreate(0));
  dWorldSetERP(world.get(), P.erp);
  dWorldSetCFM(world.get(), P.cfm);
  dWorldSetContactSurfaceLayer(world.get(), P.contact_surface_layer_m);
  dWorldSetAutoDisableFlag(world.get(), 0);
  dRandSetSeed(static_cast<unsigned long>(opt.seed));
}

void SimWorld::Impl::draw_table_and_friction(SetupDraws& draws) {
  const NoiseProfile& N = opt.noise;
  // Gravity leans with the table's tilt (file tilt plus a random one).
  Eigen::Vector2d tilt = opt.table.tilt_deg * kDeg *
                         Eigen::Vector2d(std::cos(opt.table.tilt_azimuth_deg * kDeg),
                                         std::sin(opt.table.tilt_azimuth_deg * kDeg));
  const double az = 2 * M_PI * draws.uniform(draws.rng);
  tilt += N.table_tilt_deg * kDeg * Eigen::Vector2d(std::cos(az), std::sin(az));
  const double t = tilt.norm();
  const Eigen::Vector2d dir = t > 0 ? Eigen::Vector2d(tilt / t) : Eigen::Vector2d(1, 0);
  const double g = opt.physics.gravity_m_s2;
  dWorldSetGravity(world.get(), g * std::sin(t) * dir.x(), g * std::sin(t) * dir.y(),
                   -g * std::cos(t));

  friction_scale = std::max(0.3, 1 + N.friction_variation * draws.normal(draws.rng));
  ripple_amp = N.friction_ripple_nm;
  for (int k = 0; k < 6; ++k) {
    ripple_a[k] = draws.normal(draws.rng) / std::sqrt(6.0);
    ripple_phase[k] = 2 * M_PI * draws.uniform(draws.rng);
  }
}

SimWorld::Impl::ArmLayout SimWorld::Impl::lay_out_arm() const {
  ArmLayout arm;
  arm.q0.assign(static_cast<std::size_t>(chain.dof()), 0.0);
  Iso dock_b = Iso::Identity();
  int qi = 0;
  for (std::size_t m = 0; m < chain.modules.size(); ++m) {
    const Iso dock_a = m == 0 ? base_frame(kBuildAngle) * chain.base_mount : dock_b * connection(m);
    const auto frames = module_link_frames(chain.modules[m], dock_a, arm.q0.data() + qi, &dock_b);
    for (const auto& f : frames) arm.link_world.push_back(f);
    qi += chain.modules[m].dof();
  }
  // Segments: link 0 of module 0 rides on the rig; a module's last link and
  // the next module's first link are one body.
  arm.segments.push_back({0});
  int li = 0;
  for (std::size_t m = 0; m < chain.modules.size(); ++m) {
    const int nl = static_cast<int>(chain.modules[m].links.size());
    for (int k = 0; k < nl; ++k, ++li) {
      if (m == 0 && k == 0) continue;
      if (k == 0) {
        arm.segments.back().push_back(li);  // bolted to the previous module's last link
      } else {
        arm.segments.push_back({li});
      }
    }
  }
  for (const auto& m : chain.modules)
    for (const auto& l : m.links) arm.all_links.push_back(l);
  return arm;
}

// The rig: bar + module A + the arm's first plate.
dBodyID SimWorld::Impl::build_rig(const ArmLayout& arm) {
  const double R = opt.bar.half_length_m, H = opt.pivot.height_m, s = opt.bar.section_m;
  const auto& A = opt.system_a;
  const Iso bar = rot_z(kBuildAngle) * translation(Vec3(0, 0, H));
  const Iso mod_a =
      rot_z(kBuildAngle) * translation(Vec3(-R, 0, H - s / 2 - A.module_size_m.z() / 2));
  const Vec3 bar_size(2 * R, s, s);
  std::vector<MassPart> rig_mass = {
      {bar, opt.bar.mass_kg, Vec3::Zero(), box_inertia(opt.bar.mass_kg, bar_size)},
      {mod_a, A.module_mass_kg, Vec3::Zero(), box_inertia(A.module_mass_kg, A.module_size_m)}};
  for (int li : arm.segments[0])
    rig_mass.push_back(link_mass(arm.all_links[static_cast<std::size_t>(li)],
                                 arm.link_world[static_cast<std::size_t>(li)]));
  dBodyID rig = make_body(world.get(), rig_mass);
  bodies.push_back(rig);
  const Iso rig_pose = body_pose(rig);
  rig_parts[0] = rig_pose.inverse() * bar;
  rig_parts[1] = rig_pose.inverse() * mod_a;
  return rig;
}

// The reaction wheel: a dumbbell above module A, spinning about z.
dBodyID SimWorld::Impl::build_wheel() {
  const auto& A = opt.system_a;
  const Iso frame = wheel_frame();
  const double iw = A.wheel_mass_kg * A.wheel_radius_m * A.wheel_radius_m;
  Mat3 wheel_i = Eigen::DiagonalMatrix<double, 3>(1e-6, iw, iw).toDenseMatrix();
  dBodyID wheel = make_body(world.get(), {{frame, A.wheel_mass_kg, Vec3::Zero(), wheel_i}});
  bodies.push_back(wheel);
  // Align the wheel body with its frame so it spins about its own z.
  dMatrix3 r;
  to_ode(frame.linear(), r);
  dBodySetRotation(wheel, r);
  dMass m;
  dMassSetParameters(&m, A.wheel_mass_kg, 0, 0, 0, 1e-6, iw, iw, 0, 0, 0);
  dBodySetMass(wheel, &m);
  return wheel;
}

void SimWorld::Impl::build_arm_segments(const ArmLayout& arm) {
  arm_links.resize(arm.all_links.size());
  for (std::size_t si = 0; si < arm.segments.size(); ++si) {
    int body_index = 0;
    if (si > 0) {
      std::vector<MassPart> parts;
      for (int li : arm.segments[si])
        parts.push_back(link_mass(arm.all_links[static_cast<std::size_t>(li)],
                                  arm.link_world[static_cast<std::size_t>(li)]));
      bodies.push_back(make_body(world.get(), parts));
      body_index = static_cast<int>(bodies.size()) - 1;
    }
    const Iso bp = body_pose(bodies[static_cast<std::size_t>(body_index)]);
    for (int li : arm.segments[si]) {
      auto& ref = arm_links[static_cast<std::size_t>(li)];
      ref.body = body_index;
      ref.link_in_body = bp.inverse() * arm.link_world[static_cast<std::size_t>(li)];
      ref.spec = arm.all_links[static_cast<std::size_t>(li)];
    }
  }
  for (std::size_t li = 0; li < arm_links.size(); ++li)
    arm_links[li].geom =
        add_box_geom(bodies[static_cast<std::size_t>(arm_links[li].body)], arm_links[li].spec,
                     arm.link_world[li], Kind::kArm, static_cast<int>(li));
  end_link = static_cast<int>(arm_links.size()) - 1;
}

// The pivot holds the rig on the static world; the wheel turns on the rig.
void SimWorld::Impl::build_pivot_and_wheel_joints(dBodyID rig, dBodyID wheel) {
  pivot = dJointCreateHinge(world.get(), nullptr);
  dJointAttach(pivot, rig, nullptr);
  dJointSetHingeAnchor(pivot, 0, 0, opt.pivot.height_m);
  dJointSetHingeAxis(pivot, 0, 0, 1);
  dJointSetHingeParam(pivot, dParamVel, 0);

  const Vec3 anchor = wheel_frame().translation();
  wheel_joint = dJointCreateHinge(world.get(), nullptr);
  dJointAttach(wheel_joint, wheel, rig);
  dJointSetHingeAnchor(wheel_joint, anchor.x(), anchor.y(), anchor.z());
  dJointSetHingeAxis(wheel_joint, 0, 0, 1);
  dJointSetHingeParam(wheel_joint, dParamFMax, opt.system_a.wheel_max_torque_nm);
  wheel_command = opt.system_a.wheel_start_speed_rad_s;
  // Start spinning: relative to the (resting) rig.
  if (wheel_command > 0) dBodySetAngularVel(wheel, 0, 0, wheel_command);
}

// Arm joints: hinge(child, parent), reading the initial angle.
void SimWorld::Impl::build_arm_joints(const ArmLayout& arm) {
  int li = 0, qi = 0;
  for (std::size_t m = 0; m < chain.modules.size(); ++m) {
    const auto& mod = chain.modules[m];
    for (std::size_t k = 0; k < mod.joints.size(); ++k, ++qi) {
      const int parent = li + static_cast<int>(k);
      const int child = parent + 1;
      const Iso jf = arm.link_world[static_cast<std::size_t>(child)];
      const Vec3 axis = jf.linear() * mod.joints[k].axis;
      ServoJoint sj;
      sj.spec = mod.joints[k];
      sj.joint = make_servo(
          bodies[static_cast<std::size_t>(arm_links[static_cast<std::size_t>(child)].body)],
          bodies[static_cast<std::size_t>(arm_links[static_cast<std::size_t>(parent)].body)],
          jf.translation(), axis, sj.spec);
      sj.setpoint = sj.target = sj.motor = arm.q0[static_cast<std::size_t>(qi)];
      sj.speed = sj.spec.max_speed_rad_s;
      joints.push_back(sj);
    }
    li += static_cast<int>(mod.links.size());
  }
}

void SimWorld::Impl::move_to_start_configuration() {
  const int dof = chain.dof();
  std::vector<double> q(static_cast<std::size_t>(dof), 0.0);
  for (int i = 0; i < dof && i < static_cast<int>(opt.arm.initial_joints_deg.size()); ++i)
    q[static_cast<std::size_t>(i)] = opt.arm.initial_joints_deg[static_cast<std::size_t>(i)] * kDeg;
  place(opt.rig_start_deg * kDeg, q);
  for (std::size_t i = 0; i < joints.size(); ++i)
    joints[i].setpoint = joints[i].target = joints[i].motor = q[i];
  rig_angle = opt.rig_start_deg * kDeg;
  last_pivot_angle = dJointGetHingeAngle(pivot);
}

void SimWorld::Impl::build_camera(SetupDraws& draws) {
  std::vector<int> more_ids;
  for (const TargetEntry& e : opt.more_targets) more_ids.push_back(e.tag_id);
  camera =
      std::make_unique<CameraSensor>(true_camera, opt.noise, opt.target_module.tag_id,
                                     splitmix(opt.seed ^ 0xca3e4au), board_tag_ids(opt), more_ids);
  nominal_k = pinhole(opt.camera);
  nominal_k.fx *= 1 + opt.noise.intrinsics_error * draws.normal(draws.rng);
  nominal_k.fy *= 1 + opt.noise.intrinsics_error * draws.normal(draws.rng);
  sensor_rng.seed(splitmix(opt.seed ^ 0x5e45u));
  frame_rng.seed(splitmix(opt.seed ^ 0xf4a3u));
}

Iso detail::draw_pose_error(std::mt19937_64& rng, double rot_deg, double trans_m) {
  std::normal_distribution<double> n(0, 1);
  Vec3 r, t;
  for (int k = 0; k < 3; ++k) r[k] = n(rng);
  for (int k = 0; k < 3; ++k) t[k] = n(rng);
  r *= rot_deg * kDeg / std::sqrt(3.0);
  t *= trans_m / std::sqrt(3.0);
  Iso e = Iso::Identity();
  if (r.norm() > 0) e.linear() = Eigen::AngleAxisd(r.norm(), r.normalized()).toRotationMatrix();
  e.translation() = t;
  return e;
}

// The build: drawn in a fixed order (camera mount, intrinsics, joint
// offsets, connections) from a generator of its own, seeded by build_seed
// alone, so the run's streams see no extra draw and one build seed is one
// robot whatever the run seed. With no build errors nothing is drawn.
void SimWorld::Impl::draw_build() {
  const NoiseProfile& N = opt.noise;
  true_camera = opt.camera;
  true_camera_mount = chain.camera_in_end_dock;
  true_connections.assign(chain.connections.begin(), chain.connections.end());
  build_truth = BuildTruth{};
  build_truth.build_seed = opt.build_seed;
  build_truth.has_errors = N.has_build_errors();
  build_truth.joint_zero_offsets_rad.assign(static_cast<std::size_t>(chain.dof()), 0.0);
  build_truth.connection_errors.assign(chain.modules.size(), Iso::Identity());
  if (build_truth.has_errors) {
    std::mt19937_64& rng = build_rng;
    rng.seed(splitmix(opt.build_seed ^ 0xb0117u));
    std::normal_distribution<double> n(0, 1);
    build_truth.camera_mount_error =
        draw_pose_error(rng, N.build_camera_mount_deg, N.build_camera_mount_m);
    true_camera_mount = chain.camera_in_end_dock * build_truth.camera_mount_error;
    const PinholeModel k = pinhole(opt.camera);
    true_camera.fx = k.fx * (1 + N.build_focal_relative * n(rng));
    true_camera.fy = k.fy * (1 + N.build_focal_relative * n(rng));
    true_camera.cx = k.cx + N.build_principal_point_px * n(rng);
    true_camera.cy = k.cy + N.build_principal_point_px * n(rng);
    if (true_camera.distortion.size() != 5) true_camera.distortion.assign(5, 0.0);
    true_camera.distortion[0] += N.build_k1_mean + N.build_k1_sigma * n(rng);
    for (auto& o : build_truth.joint_zero_offsets_rad) o = N.build_joint_offset_deg * kDeg * n(rng);
    for (std::size_t m = 1; m < chain.modules.size(); ++m) {
      build_truth.connection_errors[m] =
          draw_pose_error(rng, N.build_connection_deg, N.build_connection_m);
      true_connections[m] = chain.connections[m] * build_truth.connection_errors[m];
    }
  }
  build_truth.camera_in_end_dock = true_camera_mount;
  const PinholeModel t = pinhole(true_camera);
  build_truth.fx = t.fx;
  build_truth.fy = t.fy;
  build_truth.cx = t.cx;
  build_truth.cy = t.cy;
  build_truth.distortion = true_camera.distortion;
}

SimWorld::Impl::Iso SimWorld::Impl::base_frame(double rig_angle_rad) const {
  return rot_z(rig_angle_rad) * translation(Vec3(opt.bar.half_length_m, 0, opt.pivot.height_m));
}

SimWorld::Impl::Iso SimWorld::Impl::wheel_frame() const {
  const double R = opt.bar.half_length_m, H = opt.pivot.height_m, s = opt.bar.section_m;
  return rot_z(kBuildAngle) * translation(Vec3(-R, 0, H + s / 2 + 0.015));
}

std::vector<SimWorld::Impl::Iso> SimWorld::Impl::module_link_frames(const model::ModuleSpec& m,
                                                                    const Iso& dock_a,
                                                                    const double* q, Iso* dock_b) {
  std::vector<Iso> frames{dock_a};
  Iso f = dock_a;
  for (std::size_t k = 0; k < m.joints.size(); ++k) {
    const auto& j = m.joints[k];
    f = f * j.origin;
    Iso r = Iso::Identity();
    r.linear() = Eigen::AngleAxisd(q ? q[k] : 0.0, j.axis).toRotationMatrix();
    f = f * r;
    frames.push_back(f);
  }
  if (dock_b) *dock_b = f * m.dock_b;
  return frames;
}

dGeomID SimWorld::Impl::add_box_geom(dBodyID body, const model::LinkSpec& link,
                                     const Iso& link_world, Kind kind, int index) {
  if ((link.box_size_m.array() <= 0).any()) return nullptr;
  dGeomID g =
      dCreateBox(space.get(), link.box_size_m.x(), link.box_size_m.y(), link.box_size_m.z());
  dGeomSetBody(g, body);
  const Iso box = link_world * link.box_center;
  dGeomSetOffsetWorldPosition(g, box.translation().x(), box.translation().y(),
                              box.translation().z());
  dMatrix3 r;
  to_ode(box.linear(), r);
  dGeomSetOffsetWorldRotation(g, r);
  geom_infos.push_back({kind, index});
  dGeomSetData(g, &geom_infos.back());
  return g;
}

void SimWorld::Impl::place(double a, const std::vector<double>& q) {
  const auto set_pose = [](dBodyID b, const Iso& p) {
    dBodySetPosition(b, p.translation().x(), p.translation().y(), p.translation().z());
    dMatrix3 r;
    to_ode(p.linear(), r);
    dBodySetRotation(b, r);
  };
  const Iso turn = rot_z(a);
  set_pose(bodies[0], turn * body_pose(bodies[0]));
  set_pose(bodies[1], turn * body_pose(bodies[1]));
  std::vector<Iso> frames;
  Iso dock_b = Iso::Identity();
  int qi = 0;
  for (std::size_t m = 0; m < chain.modules.size(); ++m) {
    const Iso dock_a = m == 0 ? base_frame(a) * chain.base_mount : dock_b * connection(m);
    const auto f = module_link_frames(chain.modules[m], dock_a, q.data() + qi, &dock_b);
    frames.insert(frames.end(), f.begin(), f.end());
    qi += chain.modules[m].dof();
  }
  std::vector<bool> done(bodies.size(), false);
  done[0] = true;
  for (std::size_t li = 0; li < arm_links.size(); ++li) {
    const auto b = static_cast<std::size_t>(arm_links[li].body);
    if (done[b]) continue;
    set_pose(bodies[b], frames[li] * arm_links[li].link_in_body.inverse());
    done[b] = true;
  }
}

dJointID SimWorld::Impl::make_servo(dBodyID child, dBodyID parent, const Vec3& anchor,
                                    const Vec3& axis, const model::JointSpec& spec) {
  dJointID j = dJointCreateHinge(world.get(), nullptr);
  dJointAttach(j, child, parent);
  dJointSetHingeAnchor(j, anchor.x(), anchor.y(), anchor.z());
  dJointSetHingeAxis(j, axis.x(), axis.y(), axis.z());
  if (spec.lower_rad > -M_PI + 1e-6 && spec.upper_rad < M_PI - 1e-6) {
    dJointSetHingeParam(j, dParamLoStop, spec.lower_rad);
    dJointSetHingeParam(j, dParamHiStop, spec.upper_rad);
  }
  dJointSetHingeParam(j, dParamFMax, spec.max_torque_nm);
  dJointSetHingeParam(j, dParamVel, 0);
  return j;
}

}  // namespace dock6d::world::sim
