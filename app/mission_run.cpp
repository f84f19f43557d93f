// `dock6d run` with the robot world; see mission_run.hpp.
#include "app/mission_run.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>

#include "app/calibrated_robot.hpp"
#include "app/evaluator.hpp"
#include "app/faults.hpp"
#include "app/interrupt_guard.hpp"
#include "app/provenance.hpp"
#include "app/results.hpp"
#include "app/robot_clock.hpp"
#include "app/safety_envelope.hpp"
#include "app/scenario.hpp"
#include "calibration/synthetic_dataset.hpp"
#include "executive/builtin_nodes.hpp"
#include "executive/loader.hpp"
#include "executive/trace.hpp"
#include "skills/skill_nodes.hpp"
#include "world/hardware/bus_client.hpp"
#include "world/sim/sim_world.hpp"
#include "world/sim/video_recorder.hpp"

namespace dock6d::tools {
namespace {

namespace fs = std::filesystem;

// Node types of a loaded tree, subtrees included (their roots are children).
void collect_types(const exec::Node& n, std::set<std::string>& out) {
  out.insert(n.type());
  for (const auto& c : n.children()) collect_types(*c, out);
}

// What a fault's `during:` may name: the tree's node types, names, labels
// and state names.
void collect_types_and_labels(const exec::Node& n, std::set<std::string>& out) {
  out.insert(n.type());
  out.insert(n.label());
  out.insert(node_name(n.label()));
  if (const std::string state = state_name(n.label()); !state.empty()) out.insert(state);
  for (const auto& c : n.children()) collect_types_and_labels(*c, out);
}

}  // namespace

skills::TargetModuleInfo target_info(const world::sim::TargetModuleOptions& t) {
  // The target's data sheet: where its tag and marker are printed.
  skills::TargetModuleInfo info;
  info.tag_id = t.tag_id;
  info.tag_size_m = t.tag_size_m;
  info.dock_in_tag = world::sim::tag_in_target_dock(t).inverse();
  info.marker_in_dock = world::sim::marker_in_target_dock(t).translation();
  info.marker_size_m = t.marker_size_m;
  return info;
}

// Applies the scenario (resolved for the seed) to the world options.
void apply_scenario(world::sim::WorldOptions& opt, const ResolvedScenario& r,
                    const std::string& noise_override, const std::string& scenario_file) {
  opt.seed = r.seed;
  opt.target.position_m = r.target.position_m;
  opt.target.rpy_deg = r.target.rpy_deg;
  opt.target.on_wedge = r.on_wedge;
  if (r.on_wedge) opt.target.wedge_angle_deg = r.wedge_angle_deg;
  if (r.on_wedge && r.wedge_footprint_m.x() > 0) opt.target.wedge_footprint_m = r.wedge_footprint_m;
  if (!r.targets.empty()) {
    // The row's own list of target modules replaces the world's.
    opt.target_module.tag_id = r.targets.front().tag_id;
    opt.more_targets.clear();
    for (std::size_t i = 1; i < r.targets.size(); ++i) {
      world::sim::TargetEntry e;
      e.tag_id = r.targets[i].tag_id;
      e.placement.position_m = r.targets[i].placement.position_m;
      e.placement.rpy_deg = r.targets[i].placement.rpy_deg;
      opt.more_targets.push_back(e);
    }
  }
  opt.rig_start_deg = r.rig_start_deg;
  if (!r.arm_start_deg.empty()) opt.arm.initial_joints_deg = r.arm_start_deg;
  const NoiseSpec& n = r.scenario.noise;
  const std::string profile = noise_override.empty() ? n.profile : noise_override;
  if (n.terms.empty()) {
    opt.noise = world::sim::noise_profile(opt, profile);
  } else {
    YAML::Node node;
    node["base"] = profile;
    for (const auto& [k, v] : n.terms) node[k] = v;
    opt.noise = world::sim::noise_from_yaml(opt, node, scenario_file);
  }
}

exec::Registry make_robot_registry(skills::SkillContext& context,
                                   CalibrationRunContext& calibration) {
  exec::Registry registry;
  exec::register_builtin_nodes(registry);
  skills::register_skill_nodes(registry, context);
  register_safety_limits(registry);
  register_calibration_nodes(registry, context, calibration);
  return registry;
}

void register_safety_limits(exec::Registry& registry) {
  const SafetyLimits defaults;
  for (const SafetyLimitField& f : safety_limit_fields())
    registry.add_safety_limit({f.name, defaults.*f.member, f.meaning});
}

SafetyLimits safety_limits_of(const exec::Tree& tree, SafetyLimits limits) {
  for (const SafetyLimitField& f : safety_limit_fields())
    if (auto it = tree.safety_limits.find(f.name); it != tree.safety_limits.end())
      limits.*f.member = it->second;
  return limits;
}

bool mission_uses_robot(const std::string& mission_path) {
  // Load it with the real loader (skills bound to no robot) and look at the
  // node types of the tree: YAML keys alone would count state names and
  // parameter names that happen to spell a skill.
  const exec::Registry registry = make_robot_registry(skills::unbound_skill_context());
  const exec::LoadResult loaded = exec::load_mission_file(mission_path, registry);
  if (!loaded.ok()) return false;  // the executive-only path reports the errors
  std::set<std::string> names;
  collect_types(loaded.tree->root(), names);
  exec::Registry skills_only;
  skills::register_skill_nodes(skills_only, skills::unbound_skill_context());
  for (const auto& n : skills_only.names())
    if (names.count(n)) return true;
  return false;
}

std::optional<calibration::Board> calibration_board(const world::sim::WorldOptions& w) {
  if (!w.calibration_board) return std::nullopt;
  const world::sim::CalibrationBoardOptions& b = *w.calibration_board;
  return calibration::make_tag_board({.columns = b.columns,
                                      .rows = b.rows,
                                      .tag_size_m = b.tag_size_m,
                                      .gap_m = b.gap_m,
                                      .first_id = b.first_id});
}

std::string default_world_for(const std::string& /*mission_path*/) {
  return (fs::path(data_dir()) / "worlds" / "default.yaml").string();
}

std::string default_scenario_for(const std::string& /*mission_path*/) {
  return (fs::path(data_dir()) / "scenarios" / "table1.yaml").string() + "#C-1 near";
}

namespace {

// A bad input file or option: exit code 2, the reason in summary.json.
class BadInput : public std::runtime_error {
 public:
  BadInput(std::string reason, const std::string& message)
      : std::runtime_error(message), reason_(std::move(reason)) {}
  const std::string& reason() const { return reason_; }

 private:
  std::string reason_;
};

// The run's summary and where it goes. Every way out of a run writes it, so
// summary.json says how the run ended (a run that never writes again stays
// `error: incomplete`).
class RunRecord {
 public:
  explicit RunRecord(const MissionRunOptions& o)
      : out_(o.out), wall_start_(std::chrono::steady_clock::now()) {
    summary.mission = o.mission;
    summary.mission_file = o.mission;
    summary.faults_file = o.faults;
    summary.calibration_file = o.calibration;
    stamp_build(summary);
    summary.status = "error";
    summary.failure_reason = "incomplete";
    summary.failure_message = "the run did not finish (crashed or killed)";
  }

  bool writes() const { return !out_.empty(); }
  std::string path(const char* file) const { return (fs::path(out_) / file).string(); }

  // False (and a message) when --out cannot be created. A folder that
  // holds an older run's results is cleared of them first.
  bool create_out_dir() const {
    if (!writes()) return true;
    std::error_code ec;
    fs::create_directories(out_, ec);
    if (!ec) {
      clear_run_outputs(out_);
      return true;
    }
    std::cerr << "dock6d run: cannot create --out " << out_ << ": " << ec.message() << "\n";
    return false;
  }

  void write() {
    summary.wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
    if (writes()) write_summary_json(path("summary.json"), summary);
  }

  int bad_input(const BadInput& e) {
    const std::string message = e.what();
    std::cerr << message << "\n";
    summary.status = "error";
    summary.failure_reason = e.reason();
    summary.failure_message = message.substr(0, message.find('\n'));
    write();
    return 2;
  }

  // A run that threw while it was under way.
  int error(const std::exception& e, double sim_time_s) {
    summary.sim_time_s = sim_time_s;
    summary.status = "error";
    summary.failure_reason = "exception";
    summary.failure_message = e.what();
    write();
    std::cerr << "dock6d run: error: " << e.what() << "\n";
    return 2;
  }

  RunSummary summary;

 private:
  std::string out_;
  std::chrono::steady_clock::time_point wall_start_;
};

// What a run is made of, once the files are read.
struct RunInputs {
  Scenario scenario;
  std::uint64_t seed = 0;
  world::sim::WorldOptions world_options;
  FaultPlan faults;
};

// Step 1: the scenario (resolved for the seed), the world file with the
// scenario applied, and the fault plan. Writes the first summary once the
// scenario is known. Throws BadInput.
RunInputs load_inputs(const MissionRunOptions& o, RunRecord& record) {
  const std::string scenario_spec =
      o.scenario.empty() ? default_scenario_for(o.mission) : o.scenario;
  const std::string world_file = o.world.empty() ? default_world_for(o.mission) : o.world;
  RunInputs in;
  ScenarioFile scenario_file;
  // A default that cannot be read says how to give one.
  const auto defaulted = [](bool is_default, const char* option, const char* what) {
    return is_default ? fmt::format(" (the default {}; give one with {})", what, option)
                      : std::string();
  };
  try {
    const ScenarioSelection sel = parse_scenario_selection(scenario_spec);
    scenario_file = load_scenario_file(sel.path);
    in.scenario = select_scenario(scenario_file, sel.name);
    record.summary.scenario_file = sel.path;
  } catch (const ScenarioError& e) {
    throw BadInput("invalid_scenario",
                   e.what() + defaulted(o.scenario.empty(), "--scenario S.yaml#NAME", "scenario"));
  }
  record.summary.world_file = world_file;
  in.seed = o.seed.value_or(in.scenario.seed);
  RunSummary& summary = record.summary;
  summary.scenario = in.scenario.name;
  summary.category = in.scenario.category;
  summary.setting = in.scenario.setting;
  summary.seed = in.seed;
  const ResolvedScenario resolved = resolve_scenario(scenario_file, in.scenario, in.seed);
  summary.drawn_from = resolved.drawn_from;
  record.write();

  try {
    in.world_options = world::sim::load_world_options(world_file);
  } catch (const std::exception& e) {
    throw BadInput("invalid_world",
                   e.what() + defaulted(o.world.empty(), "--world W.yaml", "world"));
  }
  try {
    apply_scenario(in.world_options, resolved, o.noise, scenario_file.path);
    if (o.build_seed) in.world_options.build_seed = *o.build_seed;
    if (o.build_seed || in.world_options.noise.has_build_errors())
      summary.build_seed = in.world_options.build_seed;
  } catch (const std::exception& e) {
    throw BadInput("invalid_world", e.what());
  }
  summary.noise = in.world_options.noise.name;
  summary.noise_terms = noise_terms(in.world_options.noise);
  if (!o.faults.empty()) {
    try {
      in.faults = load_fault_plan(o.faults);
    } catch (const std::exception& e) {
      throw BadInput("invalid_faults", e.what());
    }
  }
  return in;
}

// Step 2 (after the mission is loaded): the ODE world. Throws BadInput.
std::unique_ptr<world::sim::SimWorld> build_world(const world::sim::WorldOptions& options) {
  try {
    return world::sim::SimWorld::create(options);
  } catch (const std::exception& e) {
    throw BadInput("invalid_world", e.what());
  }
}

// Step 2b: the calibration file, read for the world's robot. Throws BadInput.
std::optional<calibration::CalibrationFile> load_calibration(const std::string& path,
                                                             const world::Robot& robot) {
  if (path.empty()) return std::nullopt;
  try {
    return load_robot_calibration(path, robot);
  } catch (const std::exception& e) {
    throw BadInput("invalid_calibration", e.what());
  }
}

// What the skills were given against the world's drawn build: for a robot
// with build errors or a calibrated run (else nothing is written).
std::optional<CalibrationError> given_against_build(const world::sim::SimWorld& world,
                                                    const world::Robot& skills_robot,
                                                    const CalibratedRobot* calibrated) {
  const world::BuildTruth truth = world.build_truth();
  if (!truth.has_errors && !calibrated) return std::nullopt;
  const Eigen::VectorXd offsets =
      calibrated ? calibrated->joint_offsets_rad() : Eigen::VectorXd::Zero(world.chain().dof());
  return calibration_error(truth, world.chain(), skills_robot.chain(), offsets,
                           skills_robot.camera_intrinsics(), calibrated != nullptr);
}

// Step 3: the run's files under --out (none without it).
struct RunOutputs {
  std::unique_ptr<exec::JsonlTraceFile> trace;
  TelemetryWriter telemetry;
  std::unique_ptr<world::sim::VideoRecorder> video;

  void open(const MissionRunOptions& o, const RunRecord& record, exec::Tree& tree,
            const world::sim::SimWorld& world) {
    if (!record.writes()) return;
    trace = std::make_unique<exec::JsonlTraceFile>(record.path("trace.jsonl"));
    tree.context().add_sink(trace.get());
    telemetry.open(record.path("telemetry.csv"), world.chain().dof() + 6);
    if (o.video)
      video = std::make_unique<world::sim::VideoRecorder>(record.path("video.mp4"), world);
  }
};

// The deepest RUNNING node's path (what the video shows), "" when none runs.
std::string running_node(const exec::Node& n) {
  if (n.last_status() != exec::Status::kRunning) return "";
  for (const auto& c : n.children())
    if (std::string p = running_node(*c); !p.empty()) return p;
  return n.path();
}

// How the tree ended.
struct MissionOutcome {
  exec::Status status = exec::Status::kRunning;
  exec::FailureReason reason;
  bool interrupted = false;
  bool safety_stop = false;  // the safety envelope stopped the robot
};

// Step 4: ticks the tree on the robot's clock until it is done, times out
// or is interrupted, stepping the world between ticks and recording ground
// truth (evaluator, telemetry, video) every few ms; after a success it keeps
// the world running for the evaluator's hold check. SIGINT/SIGTERM stop it
// while it runs. Throws what the tree or the world throws.
class MissionLoop {
 public:
  MissionLoop(exec::Tree& tree, SafetyEnvelope& robot, FaultyRobot& faulty,
              world::sim::SimWorld& world, Evaluator& evaluator, UnsafeJudge& unsafe,
              RunOutputs& outputs, const skills::SkillContext& context, double telemetry_period_s)
      : tree_(tree),
        robot_(robot),
        faulty_(faulty),
        world_(world),
        evaluator_(evaluator),
        unsafe_(unsafe),
        outputs_(outputs),
        context_(context),
        tick_s_(tree.tick_period_s),
        telemetry_period_s_(telemetry_period_s) {}

  MissionOutcome run(double time_limit_s) {
    const InterruptGuard interrupt;
    MissionOutcome out = tick_until_done(time_limit_s, interrupt);
    if (out.status == exec::Status::kFailure && out.reason.empty())
      out.reason = tree_.root().failure();
    // A node that aggregated and failed in the same tick (aggregate's reach
    // refused at planning) ends the run before the evaluator's next sample.
    if (out.status != exec::Status::kSuccess) evaluator_.observe_chain();
    if (out.status == exec::Status::kSuccess && !out.interrupted) {
      hold(interrupt);
      // A signal in the hold cuts the evaluator's check short: the run did
      // not end on its own.
      if (interrupt.requested()) {
        out.interrupted = true;
        out.status = exec::Status::kFailure;
        out.reason = {"interrupted",
                      "stopped by a signal in the evaluator's hold after the mission succeeded",
                      ""};
      }
    }
    return out;
  }

 private:
  MissionOutcome tick_until_done(double time_limit_s, const InterruptGuard& interrupt) {
    MissionOutcome out;
    while (true) {
      out.status = tree_.tick();
      log_interventions();
      if (robot_.stopped()) return safety_stop(interrupt);
      if (const auto dead = faulty_.dead_module()) return module_dead(*dead, interrupt);
      if (exec::is_done(out.status)) return out;
      if (interrupt.requested()) {
        out.interrupted = true;
        tree_.halt();
        out.status = exec::Status::kFailure;
        out.reason = {"interrupted", "stopped by a signal", ""};
        return out;
      }
      if (robot_.now() >= time_limit_s) {
        tree_.halt();
        out.status = exec::Status::kFailure;
        out.reason = {"timeout",
                      fmt::format("the mission did not finish within {} s", time_limit_s), ""};
        return out;
      }
      faulty_.apply_to_world(world_);
      step_one_tick();
    }
  }

  // The envelope stopped the robot: the tree is halted, the abort (the arm
  // back the way it came, the wheel to rest) runs to its end or for
  // kAbortLimitS, and the run fails `safety_stop: <guard>`.
  MissionOutcome safety_stop(const InterruptGuard& interrupt) {
    static constexpr double kAbortLimitS = 60;
    tree_.halt();
    const double until = robot_.now() + kAbortLimitS;
    while (!robot_.at_rest() && robot_.now() < until && !interrupt.requested()) step_one_tick();
    log_interventions();
    MissionOutcome out;
    out.status = exec::Status::kFailure;
    out.safety_stop = true;
    const std::string reason = robot_.stop_reason();
    const std::string guard = reason.substr(0, reason.find(':'));
    out.reason = {std::string(exec::codes::kSafetyStop) + ": " + guard,
                  reason.substr(reason.find(':') + 2) +
                      (robot_.at_rest() ? "; the arm retracted and the wheel at rest"
                                        : "; the abort did not finish"),
                  ""};
    return out;
  }

  // A module stopped answering (the simulated bus's module timeout, as on
  // hardware): the tree is halted, the arm holds where it is (a dead
  // module's joints cannot retrace a way back), the wheel comes to rest, and
  // the run fails `module_dead`.
  MissionOutcome module_dead(const std::string& why, const InterruptGuard& interrupt) {
    robot_.stop(std::string(exec::codes::kModuleDead), why, /*retract=*/false);
    MissionOutcome out = safety_stop(interrupt);
    out.safety_stop = false;
    out.reason = {std::string(exec::codes::kModuleDead),
                  why + (robot_.at_rest() ? "; the arm holds and the wheel is at rest"
                                          : "; the wheel did not come to rest"),
                  ""};
    return out;
  }

  // The envelope's interventions as trace lines of their own (node
  // /safety/<guard>): RUNNING for one the run goes on after, FAILURE
  // safety_stop for the stop.
  void log_interventions() {
    for (const SafetyEnvelope::Event& e : robot_.take_events()) {
      if (!quiet_) std::cerr << fmt::format("[{:.2f} s] safety {}: {}\n", e.t_s, e.guard, e.cause);
      if (!outputs_.trace) continue;
      const std::string node = "/safety/" + e.guard;
      const nlohmann::json cause = e.cause;
      outputs_.trace->write_line(
          e.stop
              ? fmt::format(
                    R"({{"t":{},"node":"{}","status":"FAILURE","reason":{{"code":"{}","message":{},"node":"{}"}}}})",
                    exec::format_double(e.t_s), node,
                    e.guard == exec::codes::kModuleDead ? exec::codes::kModuleDead
                                                        : exec::codes::kSafetyStop,
                    cause.dump(), node)
              : fmt::format(R"({{"t":{},"node":"{}","status":"RUNNING","safety":{}}})",
                            exec::format_double(e.t_s), node, cause.dump()));
    }
  }

 public:
  void set_quiet(bool quiet) { quiet_ = quiet; }

 private:
  // Steps the world one tick, observing ground truth at a few ms.
  void step_one_tick() {
    const double until = robot_.now() + tick_s_;
    while (robot_.now() + 1e-9 < until) {
      robot_.wait(std::min(0.005, until - robot_.now()));
      record();
    }
  }

  // After the mission: the arm holds its last command long enough for the
  // evaluator's hold check.
  void hold(const InterruptGuard& interrupt) {
    const double until = robot_.now() + evaluator_.options().hold_s + 0.5;
    while (robot_.now() < until && !interrupt.requested()) {
      robot_.wait(0.01);
      record();
    }
  }

  void record() {
    evaluator_.observe();
    unsafe_.observe({evaluator_.last_truth(), world_.true_joint_positions(), world_.chain(),
                     world_.rig().wheel_max_speed_rad_s, world_.dock_status().contact});
    if (world_.now() + 1e-9 >= next_telemetry_s_) {
      next_telemetry_s_ += telemetry_period_s_;
      const world::TruthSnapshot t = world_.truth();
      outputs_.telemetry.row(
          t.time_s, t.rig_angle_rad, t.wheel_speed_rad_s, world_.true_joint_positions(),
          context_.last_blob_error_px,
          (t.end_dock_in_table.inverse() * t.target_dock_in_table).translation());
    }
    if (outputs_.video) {
      outputs_.video->set_caption(running_node(tree_.root()));
      outputs_.video->capture(world_);
    }
  }

  exec::Tree& tree_;
  SafetyEnvelope& robot_;
  FaultyRobot& faulty_;
  world::sim::SimWorld& world_;
  Evaluator& evaluator_;
  UnsafeJudge& unsafe_;
  RunOutputs& outputs_;
  const skills::SkillContext& context_;
  const double tick_s_;
  const double telemetry_period_s_;
  double next_telemetry_s_ = 0;
  bool quiet_ = false;
};

// Step 5: the verdict. A docking mission (one with a `dock` node) that ends
// in SUCCESS succeeds only if ground truth agrees; any other (calibrate.yaml)
// succeeds when its tree does.
void judge(RunSummary& summary, const MissionOutcome& outcome, const Verdict& v,
           const UnsafeJudge& unsafe, bool docks) {
  summary.unsafe = unsafe.unsafe();
  summary.unsafe_reasons = unsafe.reasons();
  summary.docked = v.docked;
  summary.lifted = v.lifted;
  summary.dock_error_mm = v.dock_error_mm;
  summary.dock_error_deg = v.dock_error_deg;
  summary.time_to_dock_s = v.time_docked_s;
  summary.modules_aggregated = v.modules_aggregated;
  summary.final_dof = v.final_dof;
  summary.phase_times_s = v.phase_times_s();
  summary.interrupted = outcome.interrupted;
  if (outcome.status == exec::Status::kSuccess && (v.success() || !docks)) {
    summary.status = "success";
    summary.failure_reason.clear();
    summary.failure_message.clear();
  } else if (outcome.status == exec::Status::kSuccess) {
    summary.status = "failure";
    summary.failure_reason = v.failure_reason();
    summary.failure_message =
        "the mission ended in SUCCESS but the evaluator found: " + v.failure_reason();
  } else {
    const exec::FailureReason& reason = outcome.reason;
    summary.status = "failure";
    summary.failure_reason = reason.code.empty() ? "failure" : reason.code;
    summary.failure_message =
        reason.message + (reason.node.empty() ? "" : " (at " + reason.node + ")");
  }
}

// Step 6: one line on stdout.
void print_outcome(const RunSummary& summary, const Verdict& v, bool docks) {
  if (summary.status == "success" && !docks) {
    std::cout << fmt::format(
        "mission '{}' ({}, seed {}) succeeded; {:.1f} s simulated in {:.1f} s\n", summary.mission,
        summary.scenario, summary.seed, summary.sim_time_s, summary.wall_time_s);
  } else if (summary.status == "success") {
    std::cout << fmt::format(
        "mission '{}' ({}, seed {}) succeeded: docked at t = {:.1f} s, lifted and held; dock "
        "error {:.2f} mm "
        "{:.2f} deg; {:.1f} s simulated in {:.1f} s\n",
        summary.mission, summary.scenario, summary.seed, v.time_docked_s, v.dock_error_mm,
        v.dock_error_deg, summary.sim_time_s, summary.wall_time_s);
  } else {
    std::cout << fmt::format("mission '{}' ({}, seed {}) failed: {}: {} ({:.1f} s simulated)\n",
                             summary.mission, summary.scenario, summary.seed,
                             summary.failure_reason, summary.failure_message, summary.sim_time_s);
  }
}

}  // namespace

int run_robot_mission(const MissionRunOptions& o) {
  RunRecord record(o);
  if (!record.create_out_dir()) return 2;
  try {
    RunInputs in = load_inputs(o, record);

    skills::SkillContext context;
    CalibrationRunContext calibration{o.out, calibration_board(in.world_options)};
    const exec::Registry registry = make_robot_registry(context, calibration);
    exec::LoadResult loaded = exec::load_mission_file(o.mission, registry);
    if (!loaded.ok()) throw BadInput("invalid_mission", loaded.report());
    exec::Tree& tree = *loaded.tree;
    record.summary.mission = tree.mission();
    record.summary.tree_hash = tree_hash(tree.root());

    const std::unique_ptr<world::sim::SimWorld> world = build_world(in.world_options);
    try {
      std::set<std::string> node_names;
      collect_types_and_labels(tree.root(), node_names);
      check_fault_plan(in.faults, node_names, world->chain());
    } catch (const std::exception& e) {
      throw BadInput("invalid_faults", e.what());
    }
    FaultyRobot faulty(*world, *world, in.faults);
    faulty.set_module_timeout_s(world::hardware::BusClientOptions{}.module_timeout_s);
    // The faults' node hook: which nodes run (`during:`) and dock attempts.
    FaultNodeObserver fault_observer(faulty);
    tree.context().add_sink(&fault_observer);
    struct RemoveSink {
      exec::TreeContext& context;
      exec::TraceSink* sink;
      ~RemoveSink() { context.remove_sink(sink); }
    } remove_fault_observer{tree.context(), &fault_observer};
    // The safety envelope sits below the skills, above the (faulty) robot:
    // what a fault breaks, the envelope sees as hardware would show it.
    SafetyEnvelope robot(faulty, safety_limits_of(tree));
    // The skills see the robot through the calibration file, when given
    // (--calibration, else the mission's `calibration:`).
    const std::string calibration_file =
        o.calibration.empty() ? tree.calibration_file : o.calibration;
    record.summary.calibration_file = calibration_file;
    std::optional<CalibratedRobot> calibrated;
    if (auto file = load_calibration(calibration_file, robot)) calibrated.emplace(robot, *file);
    world::Robot& skills_robot = calibrated ? static_cast<world::Robot&>(*calibrated) : robot;
    record.summary.calibration_error =
        given_against_build(*world, skills_robot, calibrated ? &*calibrated : nullptr);
    context.bind(skills_robot, target_info(in.world_options.target_module));
    RobotClock clock(robot, /*deterministic=*/true);  // time moves when the world steps
    tree.set_clock(&clock);
    RunOutputs outputs;
    outputs.open(o, record, tree, *world);
    if (o.quiet)
      tree.context().set_log([](std::string_view, const exec::Node&, std::string_view) {});
    Evaluator evaluator(*world);
    UnsafeJudge unsafe({.rig_max_speed_rad_s = robot.limits().rig_max_speed_rad_s});

    MissionOutcome outcome;
    try {
      MissionLoop loop(tree, robot, faulty, *world, evaluator, unsafe, outputs, context,
                       o.telemetry_period_s);
      loop.set_quiet(o.quiet);
      outcome = loop.run(std::min(in.scenario.time_limit_s, tree.max_time_s));
    } catch (const std::exception& e) {
      return record.error(e, world->now());
    }
    outputs.telemetry.close();
    if (outputs.video) {
      outputs.video->close();
      record.summary.video_codec = outputs.video->fourcc();
      if (!o.quiet)
        std::cout << "video: " << record.path("video.mp4") << " ("
                  << (outputs.video->fourcc() == "avc1" ? "H.264" : "MPEG-4 Part 2") << ", "
                  << outputs.video->fourcc() << ")\n";
    }

    const Verdict v = evaluator.verdict();
    record.summary.sim_time_s = world->now();
    std::set<std::string> types;
    collect_types(tree.root(), types);
    const bool docks = types.count("dock") > 0;
    judge(record.summary, outcome, v, unsafe, docks);
    if (record.writes()) {
      std::ofstream(record.path("tree.txt")) << exec::render_ascii(tree.root());
      std::ofstream(record.path("counts.jsonl")) << exec::counts_jsonl(tree.root());
    }
    record.write();
    if (!o.quiet) print_outcome(record.summary, v, docks);
    return record.summary.status == "success" ? 0 : 1;
  } catch (const BadInput& e) {
    return record.bad_input(e);
  }
}

}  // namespace dock6d::tools
