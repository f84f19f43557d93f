// SimWorld's own surface (see sim_world.hpp): the option checks, time and
// stepping, commands, the rig's data sheet and ground truth. The world's
// parts are in the sim_*.cpp files that sim_world_impl.hpp lists.
#include "world/sim/sim_world.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

#include "world/sim/sim_world_impl.hpp"

namespace dock6d::world::sim {

using namespace detail;

std::unique_ptr<SimWorld> SimWorld::create(const WorldOptions& options) {
  std::string why;
  if (options.arm.chain.modules.empty())
    throw WorldFileError(
        fmt::format("{}: the arm chain is empty (expected arm.chain_file naming a chain)",
                    options.source_file));
  if (!options.arm.chain.is_valid(&why))
    throw WorldFileError(fmt::format("{}: arm chain: {}", options.source_file, why));
  if (!options.target_module.module.is_valid(&why))
    throw WorldFileError(fmt::format("{}: target module: {} (expected target_module.module_file)",
                                     options.source_file, why));
  if (!options.arm.initial_joints_deg.empty() &&
      static_cast<int>(options.arm.initial_joints_deg.size()) != options.arm.chain.dof())
    throw WorldFileError(fmt::format(
        "{}: arm.initial_joints_deg has {} values, the chain has {} joints", options.source_file,
        options.arm.initial_joints_deg.size(), options.arm.chain.dof()));
  auto impl = std::make_unique<Impl>(options);
  impl->chain = options.arm.chain;
  impl->build();
  return std::unique_ptr<SimWorld>(new SimWorld(std::move(impl)));
}

SimWorld::SimWorld(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SimWorld::~SimWorld() = default;

double SimWorld::now() const { return impl_->now(); }

void SimWorld::wait(double dt_s) {
  if (!(dt_s > 0)) return;
  const auto end =
      static_cast<std::uint64_t>(std::llround((impl_->now() + dt_s) / impl_->step_s()));
  while (impl_->steps < end) impl_->step();
}

void SimWorld::step() { impl_->step(); }
std::uint64_t SimWorld::step_count() const { return impl_->steps; }

void SimWorld::command_joints(const Eigen::VectorXd& target_rad, double max_speed_rad_s) {
  auto& J = impl_->joints;
  if (target_rad.size() != static_cast<Eigen::Index>(J.size()))
    throw std::invalid_argument(fmt::format("command_joints: {} targets for a chain with {} joints",
                                            target_rad.size(), J.size()));
  // The servo holds its encoder's reading at the target: with a zero
  // offset (build errors) the link turns to target - offset.
  const auto& offsets = impl_->build_truth.joint_zero_offsets_rad;
  for (std::size_t i = 0; i < J.size(); ++i) {
    double t = target_rad[static_cast<Eigen::Index>(i)];
    if (impl_->build_truth.has_errors && i < offsets.size()) t -= offsets[i];
    J[i].target = std::clamp(t, J[i].spec.lower_rad, J[i].spec.upper_rad);
    J[i].speed = std::clamp(max_speed_rad_s, 0.0, J[i].spec.max_speed_rad_s);
  }
}

void SimWorld::command_joints_at(const Eigen::VectorXd& target_rad,
                                 const Eigen::VectorXd& max_speed_rad_s) {
  command_joints(target_rad, 0.0);  // checks the size, sets the targets
  auto& J = impl_->joints;
  if (max_speed_rad_s.size() != target_rad.size())
    throw std::invalid_argument(fmt::format("command_joints_at: {} speeds for {} targets",
                                            max_speed_rad_s.size(), target_rad.size()));
  for (std::size_t i = 0; i < J.size(); ++i)
    J[i].speed =
        std::clamp(max_speed_rad_s[static_cast<Eigen::Index>(i)], 0.0, J[i].spec.max_speed_rad_s);
}

void SimWorld::command_wheel_speed(double rad_s) {
  impl_->wheel_command = std::clamp(rad_s, 0.0, impl_->opt.system_a.wheel_max_speed_rad_s);
}

const model::Chain& SimWorld::chain() const { return impl_->chain; }

RigInfo SimWorld::rig() const {
  // The data sheet: the arm base sits at the bar end, R out from the pivot
  // axis (vertical through the table origin), x along the bar, z up; the
  // wheel is a dumbbell spinning about z.
  const auto& o = impl_->opt;
  RigInfo r;
  r.pivot_point = Eigen::Vector3d(-o.bar.half_length_m, 0, -o.pivot.height_m);
  r.pivot_axis = Eigen::Vector3d::UnitZ();
  r.wheel_inertia_kg_m2 = wheel_spin_inertia();
  r.wheel_max_speed_rad_s = o.system_a.wheel_max_speed_rad_s;
  return r;
}

TruthSnapshot SimWorld::truth() const {
  const auto& I = *impl_;
  TruthSnapshot t;
  t.time_s = I.now();
  t.rig_angle_rad = I.rig_angle;
  t.rig_rate_rad_s = dJointGetHingeAngleRate(I.pivot);
  t.wheel_speed_rad_s = dJointGetHingeAngleRate(I.wheel_joint);
  t.end_dock_in_table = I.end_dock();
  t.camera_in_table = I.camera_pose();
  t.target_dock_in_table = I.target_dock();
  Iso body = t.target_dock_in_table;
  Iso dock_b_in_a = Iso::Identity();
  Impl::module_link_frames(I.opt.target_module.module, Iso::Identity(), nullptr, &dock_b_in_a);
  body.translation() = t.target_dock_in_table * (0.5 * dock_b_in_a.translation());
  t.target_body_in_table = body;
  t.docked = I.latch_joint != nullptr;
  t.target_on_table = I.target_touches_support;
  t.target_height_m = I.target_lowest_z();
  const Vec3 up = t.target_dock_in_table.linear().col(2);
  const bool tipped = std::acos(std::clamp(up.dot(I.resting_normal), -1.0, 1.0)) > 30 * kDeg;
  t.target_toppled = (!t.docked && tipped) || (I.target_on_wedge && I.target_touches_table);
  t.arm_modules = static_cast<int>(I.chain.modules.size());
  t.arm_dof = I.chain.dof();
  return t;
}

const WorldOptions& SimWorld::options() const { return impl_->opt; }

double SimWorld::wheel_spin_inertia() const {
  const auto& A = impl_->opt.system_a;
  return A.wheel_mass_kg * A.wheel_radius_m * A.wheel_radius_m;
}

void SimWorld::push_target(const Eigen::Vector3d& force_n, const Eigen::Vector3d& point_in_table) {
  impl_->push_force = force_n;
  impl_->push_point = point_in_table;
  impl_->push_pending = true;
}

void SimWorld::push_rig(double torque_nm) {
  impl_->rig_torque_nm = torque_nm;
  impl_->rig_torque_pending = true;
}

void SimWorld::set_joint_torque_scale(int joint, double scale) {
  if (joint < 0 || joint >= static_cast<int>(impl_->joints.size())) return;
  impl_->joints[static_cast<std::size_t>(joint)].torque_scale = scale;
}

double SimWorld::pivot_static_friction_at(double rig_angle_rad) const {
  return impl_->friction_at(rig_angle_rad, impl_->opt.pivot.static_friction_nm);
}

}  // namespace dock6d::world::sim
