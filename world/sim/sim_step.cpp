// One physics step (see sim_world_impl.hpp): the wheel's speed servo, the
// pivot's friction, the arm's position servos, a pending push, contacts
// (sim_dock.cpp), the ODE step, the rig angle, then a camera capture when
// one is due (sim_sensors.cpp). The order is the order below.
#include <algorithm>

#include "world/sim/sim_world_impl.hpp"

namespace dock6d::world::sim {

using namespace detail;

namespace {
// Gear play: the share of a servo's torque left inside the band (bearing
// friction), and the share of the half band where a flank counts as touching.
constexpr double kBearingFriction = 0.01;
constexpr double kFlankTolerance = 0.05;
}  // namespace

void SimWorld::Impl::step() {
  const double dt = step_s();
  // Reaction wheel: speed servo with a torque limit.
  dJointSetHingeParam(wheel_joint, dParamVel, wheel_command);
  // Pivot: Coulomb friction as a zero-speed motor, viscous as a torque.
  const double rate = dJointGetHingeAngleRate(pivot);
  const auto& pv = opt.pivot;
  const double coulomb =
      std::abs(rate) < pv.stick_speed_rad_s ? pv.static_friction_nm : pv.kinetic_friction_nm;
  dJointSetHingeParam(pivot, dParamFMax, friction_at(rig_angle, coulomb));
  dJointAddHingeTorque(pivot, -pv.viscous_nm_s * friction_scale * rate);
  // Arm servos (with gear play: the gears engage only outside the band).
  const double play = 0.5 * opt.noise.backlash_deg * kDeg;
  for (auto& j : joints) servo(j, dt, play);
  apply_push();
  apply_rig_torque();
  any_end_contact = any_dock_contact = false;
  // A sleeping target is not collided with the static world: it still
  // rests where it was when it fell asleep.
  const bool target_sleeps =
      target_body >= 0 && !dBodyIsEnabled(bodies[static_cast<std::size_t>(target_body)]);
  if (!target_sleeps) target_touches_support = target_touches_table = false;
  dSpaceCollide(space.get(), this, &Impl::near_callback);
  if (any_end_contact) last_end_contact_step = steps + 1;
  if (any_dock_contact) last_dock_contact_step = steps + 1;
  if (opt.physics.stepper == "quickstep") {
    dWorldSetQuickStepNumIterations(world.get(), opt.physics.quickstep_iterations);
    dWorldQuickStep(world.get(), dt);
  } else {
    dWorldStep(world.get(), dt);
  }
  dJointGroupEmpty(contact_group.get());
  ++steps;
  const double a = dJointGetHingeAngle(pivot);
  rig_angle += wrap_pi(a - last_pivot_angle);
  last_pivot_angle = a;
  capture_if_due();
}

// A push_target() force acts on the target's dock link for one step.
void SimWorld::Impl::apply_push() {
  if (!push_pending) return;
  const auto& l = target_links[0];
  dBodyEnable(bodies[static_cast<std::size_t>(l.body)]);
  dBodyAddForceAtPos(bodies[static_cast<std::size_t>(l.body)], push_force.x(), push_force.y(),
                     push_force.z(), push_point.x(), push_point.y(), push_point.z());
  push_pending = false;
}

// A push_rig() torque acts about the pivot for one step.
void SimWorld::Impl::apply_rig_torque() {
  if (!rig_torque_pending) return;
  dJointAddHingeTorque(pivot, rig_torque_nm);
  rig_torque_pending = false;
}

// The position servo. Without gear play the link follows the ramped
// setpoint at speed = gain * error. With play the servo's P loop turns the
// motor shaft (the same law, on the motor side, where the encoder sits) and
// the gear train passes it on through a dead band: inside the band the link
// only feels the bearing friction; on a flank it moves with the motor (its
// speed plus a stiff correction for the overlap), so a load that keeps the
// link on a flank rides it smoothly. The shaft cannot pass a flank: a link
// that is held (a stop, a contact, the torque limit) holds the motor too.
void SimWorld::Impl::servo(ServoJoint& j, double dt, double play) {
  const double step = j.speed * dt;
  j.setpoint += std::clamp(j.target - j.setpoint, -step, step);
  const double q = dJointGetHingeAngle(j.joint);
  const double gain = opt.arm.servo_gain_1_s, vmax = j.spec.max_speed_rad_s;
  if (play <= 0) {
    j.motor = q;
    dJointSetHingeParam(j.joint, dParamVel,
                        std::clamp(gain * wrap_pi(j.setpoint - q), -vmax, vmax));
    dJointSetHingeParam(j.joint, dParamFMax, j.torque_scale * j.spec.max_torque_nm);
    return;
  }
  const double motor_speed = std::clamp(gain * wrap_pi(j.setpoint - j.motor), -vmax, vmax);
  j.motor = q + std::clamp(wrap_pi(j.motor + motor_speed * dt - q), -play, play);
  const double gap = wrap_pi(j.motor - q);  // where the link sits in the band
  const double contact = play * (1 - kFlankTolerance);
  if (std::abs(gap) < contact) {
    dJointSetHingeParam(j.joint, dParamVel, 0.0);
    dJointSetHingeParam(j.joint, dParamFMax,
                        kBearingFriction * j.torque_scale * j.spec.max_torque_nm);
    return;
  }
  const double overlap = gap - std::copysign(contact, gap);
  dJointSetHingeParam(j.joint, dParamVel, std::clamp(motor_speed + gain * overlap, -vmax, vmax));
  dJointSetHingeParam(j.joint, dParamFMax, j.torque_scale * j.spec.max_torque_nm);
}

// Pivot friction at an angle: the base value plus the valleys and the
// per-run ripple, times the per-run scale.
double SimWorld::Impl::friction_at(double angle, double base) const {
  double f = base;
  for (const auto& v : opt.pivot.valleys) {
    const double d = wrap_pi(angle - v.center_deg * kDeg) / (v.width_deg * kDeg);
    f += v.extra_friction_nm * std::exp(-0.5 * d * d);
  }
  if (ripple_amp > 0) {
    double r = 0;
    for (int k = 0; k < 6; ++k) r += ripple_a[k] * std::sin((k + 1) * angle + ripple_phase[k]);
    f += ripple_amp * r;
  }
  return std::max(0.0, f * friction_scale);
}

}  // namespace dock6d::world::sim
