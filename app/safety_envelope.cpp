// The safety envelope; see safety_envelope.hpp.
//
// It reads the inner robot only when a skill reads it (the readings are the
// skills' own, passed on and remembered): a backend's readings may draw
// sensor noise, and a reading more would change every later one. Once
// stopped it reads what it needs.
#include "app/safety_envelope.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "world/io/yaml_reader.hpp"

namespace dock6d::tools {
namespace {

constexpr double kArrivedRad = 0.02;      // a joint this close to its target is there
constexpr double kWatchdogFarRad = 0.05;  // the arm is on its way: a target this far off
constexpr std::size_t kMaxWayBack = 4000;
// Clamps this small are routine (a planner's target on the limit but for
// rounding, a speed controller dipping just below 0): applied, not logged.
constexpr double kQuietClampRad = 0.01;
constexpr double kQuietClampRadS = 0.5;
constexpr double kControlPeriodS = 0.005;  // the shortest step between wheel commands

double toward(double from, double to, double step) {
  if (std::abs(to - from) <= step) return to;
  return from + (to > from ? step : -step);
}

}  // namespace

const std::vector<SafetyLimitField>& safety_limit_fields() {
  using L = SafetyLimits;
  static const std::vector<SafetyLimitField> all = {
      {"joint_margin_rad", &L::joint_margin_rad,
       "joint targets are kept this far inside the chain file's joint limits"},
      {"wheel_max_accel_rad_s2", &L::wheel_max_accel_rad_s2,
       "the wheel command is slewed at most this fast (the sim's motor manages about 190)"},
      {"watchdog_s", &L::watchdog_s,
       "the arm holds where it is after this long without a skill's command or reading while "
       "it is on its way"},
      {"contact_tracking_error_rad", &L::contact_tracking_error_rad,
       "the end dock touching, unlatched, with a joint this far behind its command ..."},
      {"contact_hold_s", &L::contact_hold_s, "... for this long: safety stop (contact)"},
      {"rig_max_speed_rad_s", &L::rig_max_speed_rad_s,
       "the rig's speed as the wheel's reaction predicts it, above which: safety stop "
       "(rig_speed); 0: off"},
      {"rig_inertia_kg_m2", &L::rig_inertia_kg_m2,
       "the rig's inertia about its pivot, for that prediction"},
      {"rig_friction_n_m", &L::rig_friction_n_m,
       "the pivot's kinetic friction, for that prediction"},
      {"retract_speed_rad_s", &L::retract_speed_rad_s, "joint speed of the abort's retraction"},
      {"wheel_rest_accel_rad_s2", &L::wheel_rest_accel_rad_s2,
       "the abort ramps the wheel down at this rate"},
      {"breadcrumb_rad", &L::breadcrumb_rad,
       "spacing of the arm configurations recorded as the way back"},
  };
  return all;
}

SafetyLimits with_named_limits(SafetyLimits base,
                               const std::vector<world::hardware::NamedLimit>& limits) {
  std::vector<std::string> names;
  for (const SafetyLimitField& f : safety_limit_fields()) names.push_back(f.name);
  for (const auto& l : limits) {
    const auto it = std::find_if(safety_limit_fields().begin(), safety_limit_fields().end(),
                                 [&](const SafetyLimitField& f) { return l.name == f.name; });
    if (it == safety_limit_fields().end())
      throw world::io::YamlError(
          l.file, l.line, l.column,
          fmt::format("unknown safety limit '{}' (expected {}{})", l.name, world::io::one_of(names),
                      world::io::did_you_mean_hint(l.name, names)));
    base.*(it->member) = l.value;
  }
  return base;
}

SafetyEnvelope::SafetyEnvelope(world::Robot& inner, SafetyLimits limits)
    : ForwardingRobot(inner), limits_(limits) {}

void SafetyEnvelope::note(const std::string& guard, const std::string& cause, bool stop) {
  events_.push_back({inner_.now(), guard, cause, stop});
}

std::vector<SafetyEnvelope::Event> SafetyEnvelope::take_events() {
  std::vector<Event> out;
  out.swap(events_);
  return out;
}

std::string SafetyEnvelope::stop_reason() const {
  return stopped_ ? stop_guard_ + ": " + stop_cause_ : "";
}

Eigen::VectorXd SafetyEnvelope::joint_positions() const {
  const Eigen::VectorXd q = inner_.joint_positions();
  auto* self = const_cast<SafetyEnvelope*>(this);
  self->touched(inner_.now());
  self->remember_way(q);
  return q;
}

void SafetyEnvelope::remember_way(const Eigen::VectorXd& q) {
  last_q_rad_ = q;
  if (setpoint_rad_.size() != q.size()) setpoint_rad_ = q;  // not known before the first reading
  if (!way_back_.empty() && way_back_.back().size() != q.size()) way_back_.clear();
  if (!way_back_.empty() && (way_back_.back() - q).cwiseAbs().maxCoeff() < limits_.breadcrumb_rad)
    return;
  way_back_.push_back(q);
  if (way_back_.size() > kMaxWayBack) way_back_.pop_front();
}

Eigen::VectorXd SafetyEnvelope::clamp_targets(const Eigen::VectorXd& target_rad) {
  const world::model::Chain& chain = inner_.chain();
  Eigen::VectorXd out = target_rad;
  if (static_cast<int>(clamped_.size()) != out.size()) clamped_.assign(out.size(), false);
  int i = 0;
  for (const auto& m : chain.modules) {
    for (const auto& j : m.joints) {
      if (i >= out.size()) break;
      const double lo = j.lower_rad + limits_.joint_margin_rad;
      const double hi = std::max(lo, j.upper_rad - limits_.joint_margin_rad);
      const double c = std::clamp(out[i], lo, hi);
      const bool clamped = std::abs(c - out[i]) > kQuietClampRad;
      if (clamped && !clamped_[i])
        note("joint_limit", fmt::format("joint {} sent to {:.3f} rad, held at its limit {:.3f} rad",
                                        i, out[i], c));
      clamped_[i] = clamped;
      out[i] = c;
      ++i;
    }
  }
  return out;
}

double SafetyEnvelope::clamp_speed(int joint, double rad_s) const {
  int i = 0;
  for (const auto& m : inner_.chain().modules)
    for (const auto& j : m.joints)
      if (i++ == joint) return std::clamp(rad_s, 0.0, j.max_speed_rad_s);
  return std::max(rad_s, 0.0);
}

void SafetyEnvelope::forward_joints(const world::JointCommand& command) {
  touched(inner_.now());
  if (stopped_) return;
  holding_ = false;
  sent_rad_ = clamp_targets(command.target_rad);
  setpoint_rad_s_ =
      command.per_joint
          ? command.max_speed_rad_s
          : Eigen::VectorXd::Constant(sent_rad_.size(), std::max(command.max_speed_rad_s[0], 0.0));
  for (int i = 0; i < setpoint_rad_s_.size(); ++i)
    setpoint_rad_s_[i] = clamp_speed(i, setpoint_rad_s_[i]);
  if (setpoint_rad_.size() != sent_rad_.size()) setpoint_rad_ = last_q_or(Eigen::VectorXd());
  world::JointCommand sent = command;
  sent.target_rad = sent_rad_;
  sent.send_to(inner_);
}

Eigen::VectorXd SafetyEnvelope::last_q_or(const Eigen::VectorXd& fallback) const {
  return last_q_rad_.size() == sent_rad_.size() ? last_q_rad_ : fallback;
}

double SafetyEnvelope::wheel_speed() const {
  const double w = inner_.wheel_speed();
  auto* self = const_cast<SafetyEnvelope*>(this);
  self->touched(inner_.now());
  self->predict_rig(w);
  return w;
}

// Momentum about the pivot: the wheel's speed change dw gives the rig
// -I_wheel / I_rig * dw; the pivot's kinetic friction slows it meanwhile.
void SafetyEnvelope::predict_rig(double wheel_reading_rad_s) {
  const world::RigInfo rig = inner_.rig();
  const double t = inner_.now();
  if (!rig.known() || limits_.rig_inertia_kg_m2 <= 0 || limits_.rig_max_speed_rad_s <= 0) return;
  if (last_wheel_reading_s_ >= 0) {
    const double slow = limits_.rig_friction_n_m / limits_.rig_inertia_kg_m2 *
                        std::max(0.0, t - last_wheel_reading_s_);
    rig_speed_rad_s_ = toward(rig_speed_rad_s_, 0.0, slow);
    rig_speed_rad_s_ -= rig.wheel_inertia_kg_m2 / limits_.rig_inertia_kg_m2 *
                        (wheel_reading_rad_s - last_wheel_reading_);
  }
  last_wheel_reading_ = wheel_reading_rad_s;
  last_wheel_reading_s_ = t;
  if (!stopped_ && std::abs(rig_speed_rad_s_) > limits_.rig_max_speed_rad_s)
    stop("rig_speed",
         fmt::format("the rig turns at {:.3f} rad/s by the wheel's reaction (limit {:.3f})",
                     std::abs(rig_speed_rad_s_), limits_.rig_max_speed_rad_s));
}

void SafetyEnvelope::command_wheel_speed(double rad_s) {
  touched(inner_.now());
  if (stopped_) return;
  const double max = inner_.rig().wheel_max_speed_rad_s;
  double target = std::max(rad_s, 0.0);
  if (max > 0) target = std::min(target, max);
  const bool clamped = std::abs(target - rad_s) > kQuietClampRadS;
  if (clamped && !wheel_clamped_)
    note("wheel_limit", fmt::format("wheel sent to {:.2f} rad/s, held at {:.2f} (range 0..{:.2f})",
                                    rad_s, target, max));
  wheel_clamped_ = clamped;
  wheel_target_rad_s_ = target;
  // Commands in one instant count as one control period apart.
  const double step =
      limits_.wheel_max_accel_rad_s2 * std::max(kControlPeriodS, inner_.now() - wheel_out_s_);
  const double out = toward(wheel_out_rad_s_, target, step);
  if (out != target)
    note("wheel_limit", fmt::format("wheel step {:.2f} -> {:.2f} rad/s slewed at {:.0f} rad/s^2",
                                    wheel_out_rad_s_, target, limits_.wheel_max_accel_rad_s2));
  send_wheel(out);
}

void SafetyEnvelope::send_wheel(double rad_s) {
  wheel_out_rad_s_ = rad_s;
  wheel_out_s_ = inner_.now();
  inner_.command_wheel_speed(rad_s);
}

std::optional<world::CameraFrame> SafetyEnvelope::camera_frame() {
  touched(inner_.now());
  return inner_.camera_frame();
}

void SafetyEnvelope::command_latch(bool latch) {
  touched(inner_.now());
  if (stopped_ && latch) return;  // nothing new is grabbed after a stop
  inner_.command_latch(latch);
}

world::DockStatus SafetyEnvelope::dock_status() const {
  const_cast<SafetyEnvelope*>(this)->touched(inner_.now());
  return inner_.dock_status();
}

bool SafetyEnvelope::aggregate_latched_module(std::string* why_not) {
  touched(inner_.now());
  if (stopped_) {
    if (why_not) *why_not = "the safety envelope stopped the robot";
    return false;
  }
  const bool ok = inner_.aggregate_latched_module(why_not);
  if (ok) way_back_.clear();  // the chain grew: the old configurations no longer fit
  return ok;
}

void SafetyEnvelope::stop(const std::string& guard, const std::string& cause, bool retract) {
  if (stopped_) return;
  stopped_ = true;
  stop_guard_ = guard;
  stop_cause_ = cause;
  note(guard, cause, true);
  // Where the abort starts: the arm holds here, then retraces the way back.
  const Eigen::VectorXd q = inner_.joint_positions();
  inner_.command_joints(q, limits_.retract_speed_rad_s);
  sent_rad_ = q;
  retracting_ = retract && !inner_.dock_status().latched;
  if (!retracting_) way_back_.clear();
  retrace_since_s_ = inner_.now();
}

bool SafetyEnvelope::at_rest() const {
  return stopped_ && way_back_.empty() && wheel_out_rad_s_ == 0 &&
         inner_.wheel_speed() < 0.5;  // a reading: the wheel did come down
}

void SafetyEnvelope::wait(double dt_s) {
  if (stopped_) {
    abort_step(dt_s);
  } else {
    advance_setpoint(dt_s);
    guard(dt_s);
    // The wheel's slew goes on between commands.
    if (wheel_out_rad_s_ != wheel_target_rad_s_ && !stopped_)
      send_wheel(
          toward(wheel_out_rad_s_, wheel_target_rad_s_,
                 limits_.wheel_max_accel_rad_s2 * std::max(dt_s, inner_.now() - wheel_out_s_)));
  }
  inner_.wait(dt_s);
}

// Where the joints should be by now if nothing held them: the sent target
// approached at the sent speed.
void SafetyEnvelope::advance_setpoint(double dt_s) {
  if (setpoint_rad_.size() != sent_rad_.size() || setpoint_rad_s_.size() != sent_rad_.size())
    return;
  for (int i = 0; i < sent_rad_.size(); ++i)
    setpoint_rad_[i] = toward(setpoint_rad_[i], sent_rad_[i], setpoint_rad_s_[i] * dt_s);
}

void SafetyEnvelope::guard(double dt_s) {
  (void)dt_s;
  const double t = inner_.now();
  // Watchdog: the skills went silent with the arm still on its way.
  if (!holding_ && sent_rad_.size() > 0 && last_q_rad_.size() == sent_rad_.size() &&
      t - last_call_s_ > limits_.watchdog_s &&
      (sent_rad_ - last_q_rad_).cwiseAbs().maxCoeff() > kWatchdogFarRad) {
    const Eigen::VectorXd q = inner_.joint_positions();
    note("watchdog", fmt::format("no command or reading for {:.2f} s with the arm on its way "
                                 "(a joint {:.3f} rad from its target): holding",
                                 t - last_call_s_, (sent_rad_ - q).cwiseAbs().maxCoeff()));
    inner_.command_joints(q, limits_.retract_speed_rad_s);
    sent_rad_ = q;
    setpoint_rad_ = q;
    last_q_rad_ = q;
    holding_ = true;
  }
  // Contact guard: touching, not latched, and held back from where the
  // joints were sent (from the skills' latest reading).
  const world::DockStatus dock = inner_.dock_status();
  double behind = 0;
  int worst = -1;
  if (dock.contact && !dock.latched && last_q_rad_.size() == setpoint_rad_.size()) {
    for (int i = 0; i < last_q_rad_.size(); ++i) {
      const double e = std::abs(setpoint_rad_[i] - last_q_rad_[i]);
      if (e > behind) behind = e, worst = i;
    }
  }
  if (behind > limits_.contact_tracking_error_rad) {
    if (behind_since_s_ < 0) behind_since_s_ = t;
    if (t - behind_since_s_ >= limits_.contact_hold_s)
      stop("contact",
           fmt::format("the end dock presses on something unlatched: joint {} held {:.3f} rad "
                       "behind its command for {:.2f} s (beyond the capture envelope)",
                       worst, behind, t - behind_since_s_));
  } else {
    behind_since_s_ = -1;
  }
}

// The abort: retrace the way back (newest first), the wheel ramped to rest.
void SafetyEnvelope::abort_step(double dt_s) {
  const double t = inner_.now();
  if (wheel_out_rad_s_ > 0) {
    const double w = toward(wheel_out_rad_s_, 0.0, limits_.wheel_rest_accel_rad_s2 * dt_s);
    wheel_out_rad_s_ = w;
    wheel_out_s_ = t;
    inner_.command_wheel_speed(w);
  }
  if (!retracting_ || way_back_.empty()) return;
  const Eigen::VectorXd q = inner_.joint_positions();
  if (way_back_.back().size() != q.size()) {
    way_back_.clear();
    return;
  }
  // The next configuration back, once the arm is at the one before (or a
  // joint blocked for 3 s: go on to the next).
  if ((way_back_.back() - q).cwiseAbs().maxCoeff() < kArrivedRad || t - retrace_since_s_ > 3.0) {
    way_back_.pop_back();
    retrace_since_s_ = t;
    if (way_back_.empty()) return;
  }
  if (sent_rad_.size() != q.size() || (sent_rad_ - way_back_.back()).cwiseAbs().maxCoeff() > 0) {
    sent_rad_ = way_back_.back();
    inner_.command_joints(sent_rad_, limits_.retract_speed_rad_s);
  }
}

}  // namespace dock6d::tools
