// Fault files and the faulty robot; see faults.hpp.
#include "app/faults.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>

#include "world/io/yaml_reader.hpp"
#include "world/sim/sim_world.hpp"

namespace dock6d::tools {
namespace {

using world::io::MapReader;
using world::io::Range;

const std::vector<std::string> kTriggerKeys = {"start_s", "at_s", "duration_s", "repeat_every_s",
                                               "during"};

// "a wheel_stuck fault", "an occlusion fault".
std::string a_fault(const std::string& type) {
  const bool vowel = !type.empty() && std::string("aeiou").find(type[0]) != std::string::npos;
  return (vowel ? "an " : "a ") + type + " fault";
}

bool is_impulse(const std::string& type) {
  return type == "target_nudge" || type == "rig_disturbance";
}

Fault read_fault(const YAML::Node& item, const std::string& path, const std::string& name) {
  if (!item.IsMap() || !item["type"])
    world::io::fail(path, item, "a fault needs a type (expected {type: camera_blackout, ...})");
  Fault f;
  f.file = path;
  f.line = item.Mark().line + 1;
  f.column = item.Mark().column + 1;
  {
    MapReader peek(item, path, name, "a fault");
    const YAML::Node type = peek.node("type");
    f.type = world::io::read_text(type, path, peek.key_name("type"));
    std::vector<std::string> kinds;
    for (const auto& [k, keys] : fault_kinds()) kinds.push_back(k);
    if (!fault_kinds().count(f.type))
      peek.fail(type,
                fmt::format("unknown fault type '{}' (expected {}{})", f.type,
                            world::io::one_of(kinds), world::io::did_you_mean_hint(f.type, kinds)));
  }
  MapReader r(item, path, name, a_fault(f.type));
  r.allow("type");
  // `at_s` is `start_s` by another name; of the two, the later in the file counts.
  r.allow("start_s");
  r.allow("at_s");
  for (const auto& kv : item) {
    const std::string k = kv.first.Scalar();
    if (k == "start_s" || k == "at_s")
      f.start_s = world::io::read_number(kv.second, path, r.key_name(k), Range::non_negative());
  }
  double duration_s = 0;
  if (r.get("duration_s", duration_s, Range::positive())) f.duration_s = duration_s;
  r.get("repeat_every_s", f.repeat_every_s, Range::positive());
  if (f.repeat_every_s > 0 && f.duration_s && *f.duration_s >= f.repeat_every_s)
    r.fail(r.node("repeat_every_s"),
           fmt::format("'{}' is {} s, not longer than duration_s {} s (expected the fault to end "
                       "before it starts again)",
                       r.key_name("repeat_every_s"), f.repeat_every_s, *f.duration_s));
  r.get("during", f.during, world::io::Text::kNonEmpty);
  for (const std::string& key : fault_kinds().at(f.type)) {
    if (key == "count") r.get(key, f.count, Range::at_least(1));
    if (key == "attempts") r.get(key, f.attempts, Range::at_least(1));
    if (key == "on_attempt") r.get(key, f.on_attempt, Range::at_least(1));
    if (key == "joint") r.get(key, f.joint, Range::non_negative());
    if (key == "module") r.get(key, f.module, Range::non_negative());
    if (key == "offset_deg") r.get(key, f.offset_deg);
    if (key == "drift_rad_s") r.get(key, f.drift_rad_s);
    if (key == "torque_fraction") r.get(key, f.torque_fraction, Range::in_half_open(0, 1));
    if (key == "max_rad_s") f.max_rad_s = r.number(key, Range::non_negative());
    if (key == "sigma") r.get(key, f.sigma, Range::positive());
    if (key == "rect_px") {
      f.rect_px = r.numbers(key, world::io::Count::exactly(4), Range::non_negative());
      if (f.rect_px[2] <= 0 || f.rect_px[3] <= 0)
        r.fail(r.node(key), fmt::format("'{}' has no area (expected [x, y, width, height] with a "
                                        "positive width and height)",
                                        r.key_name(key)));
    }
    if (key == "grey") r.get(key, f.grey, Range::in(0, 255));
    if (key == "force_n") r.get(key, f.force_n);
    if (key == "impulse_n_s") f.impulse_n_s = r.vector3(key);
    if (key == "impulse_n_m_s") f.impulse_n_m_s = r.number(key);
    if (key == "delay_s") f.delay_s = r.number(key, Range::non_negative());
    if (key == "jitter_s") r.get(key, f.jitter_s, Range::non_negative());
    if (key == "seed") r.get(key, f.seed);
  }
  for (const std::string& key : kTriggerKeys) r.allow(key);
  r.finish();
  if (f.type == "latch_failure") {
    const bool counted = f.count > 0 || f.attempts > 0 || f.on_attempt > 0;
    const bool timed = item["start_s"] || item["at_s"] || f.duration_s || !f.during.empty();
    if (counted && timed)
      r.fail(item,
             "a latch_failure is either counted (count, attempts or on_attempt) or timed "
             "(start_s, duration_s, during), not both (expected one of the two)");
    if (!counted && !timed) f.count = 1;  // what a bare latch_failure always meant
  }
  if (f.type == "target_push" && !f.duration_s) f.duration_s = 0.001;  // one control tick
  return f;
}

// expect: docked | {outcome: docked} | {outcome: stopped, reason: CODE or
// [CODE, ...], within_s: S}
FaultExpectation read_expectation(const YAML::Node& node, const std::string& path) {
  FaultExpectation e;
  const std::string expected = "expected docked or {outcome: stopped, reason: CODE, within_s: S}";
  if (node.IsScalar()) {
    e.outcome = node.Scalar();
    if (e.outcome != "docked")
      world::io::fail(path, node, fmt::format("expect: '{}' ({})", e.outcome, expected));
    return e;
  }
  if (!node.IsMap()) world::io::fail(path, node, "expect: not a mapping (" + expected + ")");
  MapReader r(node, path, "expect", "the expectation");
  e.outcome = r.choice("outcome", {"docked", "stopped"});
  if (e.outcome == "stopped") {
    const YAML::Node reason = r.required("reason");
    if (reason.IsSequence()) {
      for (std::size_t i = 0; i < reason.size(); ++i)
        e.reasons.push_back(world::io::read_text(reason[i], path, r.key_name("reason")));
    } else {
      e.reasons.push_back(world::io::read_text(reason, path, r.key_name("reason")));
    }
    if (e.reasons.empty())
      r.fail(reason, fmt::format("'{}' names no failure code (expected reason: CODE)",
                                 r.key_name("reason")));
    r.get("within_s", e.within_s, Range::positive());
  }
  r.finish();
  return e;
}

}  // namespace

bool FaultExpectation::met_by(const std::string& status, const std::string& failure_reason,
                              double sim_time_s) const {
  if (outcome == "docked") return status == "success";
  if (outcome != "stopped" || status != "failure") return false;
  if (within_s > 0 && sim_time_s > within_s + 1e-9) return false;
  for (const std::string& r : reasons)
    if (failure_reason == r || failure_reason.rfind(r + ":", 0) == 0) return true;
  return false;
}

std::string FaultExpectation::text() const {
  if (outcome != "stopped") return outcome;
  std::string t = "stopped: ";
  for (std::size_t i = 0; i < reasons.size(); ++i) t += (i ? " or " : "") + reasons[i];
  if (within_s > 0) t += fmt::format(" by {:g} s", within_s);
  return t;
}

std::string node_name(const std::string& label) {
  const auto open = label.rfind('[');
  if (open == std::string::npos || label.empty() || label.back() != ']') return label;
  return label.substr(0, open);
}

std::string state_name(const std::string& label) {
  const auto open = label.rfind('[');
  if (open == std::string::npos || label.empty() || label.back() != ']') return "";
  const std::string inside = label.substr(open + 1, label.size() - open - 2);
  if (inside.empty() || inside.find_first_not_of("0123456789") == std::string::npos) return "";
  return inside;
}

const std::map<std::string, std::vector<std::string>>& fault_kinds() {
  static const std::map<std::string, std::vector<std::string>> kinds = {
      {"camera_blackout", {}},
      {"frozen_frame", {}},
      {"image_noise", {"sigma", "seed"}},
      {"occlusion", {"rect_px", "grey"}},
      {"encoder_offset", {"joint", "offset_deg"}},
      {"encoder_drift", {"joint", "drift_rad_s"}},
      {"joint_stall", {"joint"}},
      {"joint_limp", {"joint", "torque_fraction"}},
      {"module_dead", {"module"}},
      {"wheel_stuck", {}},
      {"wheel_saturation", {"max_rad_s"}},
      {"latch_failure", {"count", "attempts", "on_attempt"}},
      {"target_push", {"force_n"}},
      {"target_nudge", {"impulse_n_s"}},
      {"rig_disturbance", {"impulse_n_m_s"}},
      {"command_latency", {"delay_s", "jitter_s", "seed"}},
      {"sensor_latency", {"delay_s", "jitter_s", "seed"}},
  };
  return kinds;
}

std::vector<std::pair<std::string, std::string>> FaultPlan::node_names() const {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& f : faults)
    if (!f.during.empty())
      out.emplace_back(f.during, fmt::format("{}:{}:{}", f.file, f.line, f.column));
  return out;
}

FaultPlan parse_fault_plan(const std::string& text, const std::string& path) {
  const YAML::Node root = world::io::parse_yaml(text, path);
  if (!root.IsMap() || !root["faults"] || !root["faults"].IsSequence())
    world::io::fail(path, root,
                    "a fault file needs 'faults:' with a list (expected faults: [...])");
  MapReader top(root, path, "", "the fault file");
  const YAML::Node list = top.node("faults");
  FaultPlan plan;
  if (top.has("expect")) plan.expect = read_expectation(top.node("expect"), path);
  top.finish();
  for (std::size_t i = 0; i < list.size(); ++i)
    plan.faults.push_back(read_fault(list[i], path, fmt::format("faults[{}]", i)));
  return plan;
}

FaultPlan load_fault_plan(const std::string& path) {
  return parse_fault_plan(world::io::read_text_file(path, "fault file"), path);
}

void check_fault_plan(const FaultPlan& plan, const std::set<std::string>& node_names,
                      const world::model::Chain& chain) {
  const std::vector<std::string> names(node_names.begin(), node_names.end());
  for (const auto& f : plan.faults) {
    const auto fail = [&](const std::string& message) {
      throw world::io::YamlError(f.file, f.line, f.column, message);
    };
    if (!f.during.empty() && !node_names.count(f.during))
      fail(
          fmt::format("{} is during '{}', which is no node of the mission (expected a node "
                      "type, name or label of its tree{})",
                      a_fault(f.type), f.during, world::io::did_you_mean_hint(f.during, names)));
    const bool joint_kind = f.type == "encoder_offset" || f.type == "encoder_drift" ||
                            f.type == "joint_stall" || f.type == "joint_limp";
    if (joint_kind && f.joint >= chain.dof())
      fail(fmt::format("{} on joint {}, but the arm has {} joints (expected 0 to {})",
                       a_fault(f.type), f.joint, chain.dof(), chain.dof() - 1));
    const int modules = static_cast<int>(chain.modules.size());
    if (f.type == "module_dead" && f.module >= modules)
      fail(
          fmt::format("a module_dead fault on module {}, but the arm has {} modules (expected 0 "
                      "to {})",
                      f.module, modules, modules - 1));
  }
}

// --- FaultyRobot ------------------------------------------------------------

FaultyRobot::FaultyRobot(world::Robot& inner, const world::GroundTruth& truth,
                         const FaultPlan& plan)
    : ForwardingRobot(inner), truth_(truth), plan_(plan), drift_rad_(plan.faults.size(), 0.0) {
  std::uint64_t seed = 1;
  for (const auto& f : plan.faults)
    if (f.type == "command_latency" || f.type == "sensor_latency") {
      seed = f.seed;
      break;
    }
  latency_rng_.seed(seed);
}

std::optional<FaultyRobot::Occurrence> FaultyRobot::occurrence(const Fault& f) const {
  double origin = 0;
  long long spell = 0;
  if (!f.during.empty()) {
    const Running* match = nullptr;
    for (const auto& [node, r] : running_)
      if ((r.type == f.during || r.label == f.during || r.name == f.during ||
           r.state == f.during) &&
          (!match || r.since_s > match->since_s))
        match = &r;
    if (!match) return std::nullopt;
    origin = match->since_s;
    spell = match->spell;
  }
  double local = inner_.now() - origin - f.start_s;
  if (local < -1e-12) return std::nullopt;
  local = std::max(local, 0.0);
  long long k = 0;
  if (f.repeat_every_s > 0) {
    k = static_cast<long long>(std::floor(local / f.repeat_every_s));
    local -= static_cast<double>(k) * f.repeat_every_s;
  }
  if (!is_impulse(f.type) && f.duration_s && local >= *f.duration_s) return std::nullopt;
  return Occurrence{spell * 1000000 + k,
                    origin + f.start_s + static_cast<double>(k) * f.repeat_every_s};
}

bool FaultyRobot::any_active(const std::string& type) const {
  for (const auto& f : plan_.faults)
    if (f.type == type && active(f)) return true;
  return false;
}

double FaultyRobot::encoder_bias(int joint) const {
  double bias = 0;
  for (std::size_t i = 0; i < plan_.faults.size(); ++i) {
    const Fault& f = plan_.faults[i];
    if (f.joint != joint) continue;
    if (f.type == "encoder_offset" && active(f)) bias += f.offset_deg * M_PI / 180;
    if (f.type == "encoder_drift") bias += drift_rad_[i];  // a drift stays once it happened
  }
  return bias;
}

void FaultyRobot::wait(double dt_s) {
  // The joints a stall or a dead module holds, from the moment it begins.
  std::map<int, bool> hold;  // joint -> held by a dead module (its encoder is stale too)
  const world::model::Chain& chain = inner_.chain();
  for (const auto& f : plan_.faults) {
    if (f.type == "joint_stall" && active(f)) hold.emplace(f.joint, false);
    if (f.type == "module_dead" && active(f) && f.module < static_cast<int>(chain.modules.size())) {
      int first = 0;
      for (int m = 0; m < f.module; ++m) first += chain.modules[static_cast<std::size_t>(m)].dof();
      for (int j = 0; j < chain.modules[static_cast<std::size_t>(f.module)].dof(); ++j)
        hold[first + j] = true;
    }
  }
  for (std::size_t i = 0; i < plan_.faults.size(); ++i) {
    const Fault& f = plan_.faults[i];
    if (f.type != "module_dead") continue;
    if (active(f))
      dead_since_s_.try_emplace(i, inner_.now());
    else
      dead_since_s_.erase(i);
  }
  bool changed = false;
  for (auto it = held_at_.begin(); it != held_at_.end();)
    if (!hold.count(it->first)) {
      it = held_at_.erase(it);
      changed = true;
    } else {
      ++it;
    }
  dead_joints_.clear();
  if (!hold.empty()) {
    const Eigen::VectorXd q = inner_.joint_positions();
    for (const auto& [j, dead] : hold) {
      if (j < 0 || j >= q.size()) continue;
      if (dead) dead_joints_.insert(j);
      if (!held_at_.count(j)) {
        held_at_[j] = q[j];
        changed = true;
      }
    }
  }
  if (changed && last_joints_) send_joints();

  // Encoder drift grows while its fault acts.
  for (std::size_t i = 0; i < plan_.faults.size(); ++i)
    if (plan_.faults[i].type == "encoder_drift" && active(plan_.faults[i]))
      drift_rad_[i] += plan_.faults[i].drift_rad_s * dt_s;

  // Time moves, delivering the delayed commands when they are due.
  if (pending_.empty()) {
    inner_.wait(dt_s);
    record_readings();
    return;
  }
  const double end_s = inner_.now() + dt_s;
  while (!pending_.empty() && pending_.front().due_s <= end_s) {
    if (pending_.front().due_s > inner_.now()) {
      inner_.wait(pending_.front().due_s - inner_.now());
      record_readings();
    }
    const auto command = std::move(pending_.front().command);
    pending_.pop_front();
    command();
  }
  if (end_s > inner_.now()) inner_.wait(end_s - inner_.now());
  record_readings();
}

double FaultyRobot::reading_delay_s(const Fault& f) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  return f.delay_s + (f.jitter_s > 0 ? f.jitter_s * u(latency_rng_) : 0.0);
}

void FaultyRobot::record_readings() {
  for (const auto& f : plan_.faults) {
    if (f.type != "sensor_latency") continue;
    if (!active(f)) {
      readings_.clear();
      return;
    }
    const Eigen::VectorXd q = inner_.joint_positions();
    const double wheel = inner_.wheel_speed();
    // At the fault's start the reading of now stands until the late ones come.
    if (readings_.empty()) readings_.push_back({inner_.now(), q, wheel});
    readings_.push_back({inner_.now() + reading_delay_s(f), q, wheel});
    // Keep one reading that is already available, and those still to come.
    while (readings_.size() > 1 && readings_[1].available_s <= inner_.now()) readings_.pop_front();
    return;
  }
}

Eigen::VectorXd FaultyRobot::joint_positions() const {
  Eigen::VectorXd q = readings_.empty() ? inner_.joint_positions() : readings_.front().q;
  for (const int j : dead_joints_)
    if (j < q.size()) q[j] = held_at_.at(j);  // a dead module's encoders say what they last did
  for (int j = 0; j < q.size(); ++j) q[j] += encoder_bias(j);
  return q;
}

double FaultyRobot::wheel_speed() const {
  return readings_.empty() ? inner_.wheel_speed() : readings_.front().wheel;
}

void FaultyRobot::deliver(std::function<void()> command) {
  for (const auto& f : plan_.faults)
    if (f.type == "command_latency" && active(f)) {
      double due = inner_.now() + reading_delay_s(f);
      if (!pending_.empty()) due = std::max(due, pending_.back().due_s);  // in order
      pending_.push_back({due, std::move(command)});
      return;
    }
  if (!pending_.empty()) {
    pending_.push_back({std::max(inner_.now(), pending_.back().due_s), std::move(command)});
    return;
  }
  command();
}

void FaultyRobot::send_joints() {
  world::JointCommand c = *last_joints_;
  for (const auto& [j, held] : held_at_)
    if (j < c.target_rad.size()) c.target_rad[j] = held;
  deliver([this, c] { c.send_to(inner_); });
}

void FaultyRobot::forward_joints(const world::JointCommand& command) {
  // The miscalibrated encoder: what the skill commands is off the same way.
  world::JointCommand c = command;
  for (int j = 0; j < c.target_rad.size(); ++j) c.target_rad[j] -= encoder_bias(j);
  last_joints_ = c;
  send_joints();
}

void FaultyRobot::command_wheel_speed(double rad_s) {
  if (any_active("wheel_stuck")) return;
  for (const auto& f : plan_.faults)
    if (f.type == "wheel_saturation" && active(f)) rad_s = std::min(rad_s, f.max_rad_s);
  deliver([this, rad_s] { inner_.command_wheel_speed(rad_s); });
}

std::optional<world::CameraFrame> FaultyRobot::camera_frame() {
  std::optional<world::CameraFrame> frame = inner_.camera_frame();
  // Sensor latency: frames wait in a queue until they are due.
  for (const auto& f : plan_.faults)
    if (f.type == "sensor_latency" && (active(f) || !frames_.empty())) {
      if (frame) {
        const double due = active(f) ? frame->stamp_s + reading_delay_s(f) : frame->stamp_s;
        frames_.emplace_back(std::max(due, frames_.empty() ? due : frames_.back().first), *frame);
      }
      frame.reset();
      while (!frames_.empty() && frames_.front().first <= inner_.now()) {
        frame = frames_.front().second;  // the newest due one wins
        frames_.pop_front();
      }
      break;
    }
  if (!frame) return frame;
  bool frozen = false;
  for (const auto& f : plan_.faults)
    if (f.type == "frozen_frame" && active(f)) frozen = true;
  if (frozen) {
    if (!frozen_)
      frozen_ = world::CameraFrame{frame->stamp_s, frame->sequence, frame->image.clone()};
    // The driver keeps sending the picture it froze on, with new stamps.
    frame->image = frozen_->image.clone();
  } else {
    frozen_.reset();
  }
  for (const auto& f : plan_.faults) {
    if (!active(f)) continue;
    if (f.type == "image_noise") {
      cv::Mat noise(frame->image.size(), CV_16SC3);
      cv::RNG rng(f.seed * 1000003ULL + frame->sequence);
      rng.fill(noise, cv::RNG::NORMAL, 0.0, f.sigma);
      cv::Mat noisy;
      frame->image.convertTo(noisy, CV_16SC3);
      noisy += noise;
      noisy.convertTo(frame->image, CV_8UC3);  // saturates into 0-255
    }
    if (f.type == "occlusion") {
      const cv::Rect r = cv::Rect(static_cast<int>(f.rect_px[0]), static_cast<int>(f.rect_px[1]),
                                  static_cast<int>(f.rect_px[2]), static_cast<int>(f.rect_px[3])) &
                         cv::Rect(0, 0, frame->image.cols, frame->image.rows);
      if (r.area() > 0) {
        frame->image = frame->image.clone();
        frame->image(r).setTo(cv::Scalar::all(f.grey));
      }
    }
  }
  if (any_active("camera_blackout")) return std::nullopt;
  return frame;
}

void FaultyRobot::command_latch(bool latch) {
  if (latch) {
    ++latch_commands_;
    for (const auto& f : plan_.faults) {
      if (f.type != "latch_failure") continue;
      if (f.count > 0 && latch_commands_ <= f.count) return;
      if (f.attempts > 0 && in_dock_ && dock_attempts_ <= f.attempts) return;
      if (f.on_attempt > 0 && in_dock_ && dock_attempts_ == f.on_attempt) return;
      if (f.count == 0 && f.attempts == 0 && f.on_attempt == 0 && active(f)) return;
    }
    // A dead module does not answer: the end dock's latch is on the last module.
    const int last = static_cast<int>(inner_.chain().modules.size()) - 1;
    for (const auto& f : plan_.faults)
      if (f.type == "module_dead" && f.module == last && active(f)) return;
  }
  deliver([this, latch] { inner_.command_latch(latch); });
}

void FaultyRobot::apply_to_world(world::sim::SimWorld& world) {
  for (std::size_t i = 0; i < plan_.faults.size(); ++i) {
    const Fault& f = plan_.faults[i];
    if (f.type == "target_push" && active(f)) {
      world.push_target(f.force_n, truth_.truth().target_dock_in_table.translation());
    } else if (is_impulse(f.type)) {
      const auto occ = occurrence(f);
      if (!occ) continue;
      const auto fired = fired_.find(i);
      if (fired != fired_.end() && fired->second == occ->id) continue;
      fired_[i] = occ->id;
      // The impulse in one physics step: a force of impulse / step.
      const double step_s = world.options().physics.step_s;
      if (f.type == "target_nudge")
        world.push_target(f.impulse_n_s / step_s,
                          truth_.truth().target_dock_in_table.translation());
      else
        world.push_rig(f.impulse_n_m_s / step_s);
    } else if (f.type == "joint_limp") {
      world.set_joint_torque_scale(f.joint, active(f) ? f.torque_fraction : 1.0);
    }
  }
}

std::optional<std::string> FaultyRobot::dead_module() const {
  for (const auto& [i, since_s] : dead_since_s_) {
    const double silent_s = inner_.now() - since_s;
    if (silent_s + 1e-9 >= module_timeout_s_)
      return fmt::format(
          "module {} has not answered for {:.2f} s (the bus's module timeout {:g} s)",
          plan_.faults[i].module, silent_s, module_timeout_s_);
  }
  return std::nullopt;
}

void FaultyRobot::node_started(const void* node, const std::string& type,
                               const std::string& label) {
  running_[node] =
      Running{type, label, node_name(label), state_name(label), inner_.now(), ++spells_};
  if (type == "dock") {
    ++dock_attempts_;
    in_dock_ = true;
  }
}

void FaultyRobot::node_stopped(const void* node) {
  const auto it = running_.find(node);
  if (it == running_.end()) return;
  if (it->second.type == "dock") in_dock_ = false;
  running_.erase(it);
}

void FaultNodeObserver::on_event(const exec::TraceEvent& event) {
  if (event.status == exec::Status::kRunning)
    robot_.node_started(event.node, event.node->type(), event.node->label());
  else
    robot_.node_stopped(event.node);
}

}  // namespace dock6d::tools
