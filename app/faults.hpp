// Fault injection for `dock6d run --faults F.yaml` (missions/faults/; the
// format, every kind with its keys, units and defaults, is documented in
// missions/README.md, "Fault files"): a Robot that wraps the world's and
// breaks it on a schedule, plus the few faults only the world can make
// (pushes, impulses, a limp joint). The skills see only the wrapped Robot,
// so a fault is exactly what the hardware would show them.
//
//   faults:
//     - {type: camera_blackout, start_s: 20, duration_s: 3}   # no frames
//     - {type: latch_failure, attempts: 1}     # the first dock attempt's latching does nothing
//     - {type: wheel_stuck, start_s: 5, duration_s: 4}        # wheel commands ignored
//     - {type: encoder_offset, joint: 2, offset_deg: 1.5}     # a miscalibrated joint
//     - {type: occlusion, during: execute, rect_px: [0, 0, 320, 480]}
//     - {type: rig_disturbance, start_s: 30, repeat_every_s: 20, impulse_n_m_s: 0.02}
//
// When a fault acts (its trigger): from start_s for duration_s (absent: for
// good), every repeat_every_s again; with `during: NODE` the same times are
// counted from each moment a node of that type (or name, or label) starts running,
// and the fault ends when the node stops. `during: STATE` (a state of a
// state_machine) is the same for the state: from entering it to leaving it. The node observer is a
// trace sink (FaultNodeObserver) the mission run adds to the tree.
//
// Errors are world::io::YamlError (a std::runtime_error):
// `file:line:column: what (expected ...)`; the file is read with the strict
// reader of world/io/yaml_reader.hpp.
#pragma once

#include <Eigen/Core>
#include <deque>
#include <functional>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "executive/node.hpp"
#include "world/forwarding_robot.hpp"
#include "world/ground_truth.hpp"

namespace dock6d::world::sim {
class SimWorld;
}

namespace dock6d::tools {

// One fault of a file. Which keys a kind takes is in fault_kinds(); the
// others keep these defaults.
struct Fault {
  std::string type;
  // --- when (every kind) ---
  double start_s = 0;                // from the run's start, or from the node's (during)
  std::optional<double> duration_s;  // absent: for good (pushes: one control tick)
  double repeat_every_s = 0;         // 0: once
  std::string during;                // a node type or label; empty: the run's clock
  // --- latch_failure: which latch commands do nothing ---
  int count = 0;       // the first `count` latch commands
  int attempts = 0;    // every latch command of the first `attempts` dock attempts
  int on_attempt = 0;  // every latch command of the on_attempt-th dock attempt
  // --- what ---
  int joint = 0;                // encoder_offset, encoder_drift, joint_stall, joint_limp
  int module = 0;               // module_dead: the arm's module (0: the one at the base)
  double offset_deg = 0;        // encoder_offset
  double drift_rad_s = 0;       // encoder_drift
  double torque_fraction = 0;   // joint_limp: the share of the servo's torque left
  double max_rad_s = 0;         // wheel_saturation: commands clamped to this
  double sigma = 40;            // image_noise: grey levels (0-255)
  std::vector<double> rect_px;  // occlusion: x, y, width, height
  double grey = 0;              // occlusion: the grey level of the cover
  Eigen::Vector3d force_n = Eigen::Vector3d::Zero();      // target_push
  Eigen::Vector3d impulse_n_s = Eigen::Vector3d::Zero();  // target_nudge, table frame
  double impulse_n_m_s = 0;                               // rig_disturbance, about the pivot axis
  double delay_s = 0;                                     // command_latency, sensor_latency
  double jitter_s = 0;                                    // ... plus uniform [0, jitter_s), seeded
  std::uint64_t seed = 1;                                 // image_noise, latencies
  // Where the fault is in its file (for messages about it after loading).
  std::string file;
  int line = 0, column = 0;
};

// A node's name in its label: "approach" of "approach[3]" (the loader adds
// the index to the `name:` or, without one, to the type).
std::string node_name(const std::string& label);
// The state a node's label says it is the tree of: "seek" of
// "recover[seek]" (the loader labels a state's tree so); "" for "dock[3]".
std::string state_name(const std::string& label);

// The kinds, each with the keys it takes besides `type` and the trigger keys.
const std::map<std::string, std::vector<std::string>>& fault_kinds();

// What a fault file says its faults should lead to (`expect:`), for the
// fault-matrix table of `dock6d batch --faults DIR`: the run docks, or it
// stops (fails) with `reason` (a failure code; `safety_stop` also matches
// `safety_stop: <guard>`) by the time within_s of simulated time.
struct FaultExpectation {
  std::string outcome;               // "docked" or "stopped"; empty: the file says nothing
  std::vector<std::string> reasons;  // stopped: any of these failure codes
  double within_s = 0;               // stopped: by this simulated time (0: no bound)
  // Whether a run that ended with `status` and `failure_reason` at
  // `sim_time_s` met it (always false when outcome is empty).
  bool met_by(const std::string& status, const std::string& failure_reason,
              double sim_time_s) const;
  // "docked", "stopped: module_dead by 60 s", "stopped: wheel_fault or arm_stalled".
  std::string text() const;
};

struct FaultPlan {
  std::vector<Fault> faults;
  FaultExpectation expect;
  // The `during:` names, each with where it is written ("file:line:column").
  std::vector<std::pair<std::string, std::string>> node_names() const;
};

FaultPlan load_fault_plan(const std::string& path);
FaultPlan parse_fault_plan(const std::string& text, const std::string& path);
// Checks a plan against the mission and the robot it will run on: every
// `during:` names a node type or label of the tree (`node_names`), every
// joint and module is one of the chain's. Throws world::io::YamlError at the
// fault, with a did-you-mean for a node name.
void check_fault_plan(const FaultPlan& plan, const std::set<std::string>& node_names,
                      const world::model::Chain& chain);

// The faulty robot. Hardware-like faults happen here, at the Robot
// interface; apply_to_world() makes the world-side ones (target_push,
// target_nudge, rig_disturbance, joint_limp) and must be called once a
// control tick. Time moves only in wait(), which also delivers delayed
// commands and records delayed readings.
class FaultyRobot final : public world::ForwardingRobot {
 public:
  FaultyRobot(world::Robot& inner, const world::GroundTruth& truth, const FaultPlan& plan);
  // The calls the faults act on; the others go to `inner` unchanged.
  void wait(double dt_s) override;
  Eigen::VectorXd joint_positions() const override;
  double wheel_speed() const override;
  void command_wheel_speed(double rad_s) override;
  std::optional<world::CameraFrame> camera_frame() override;
  void command_latch(bool latch) override;

  // The world-side faults due now. `world` is the world `inner` is.
  void apply_to_world(world::sim::SimWorld& world);

  // What the node observer reports: a node of `type` (labelled `label`)
  // started or stopped running. A `dock` node starting is a dock attempt.
  void node_started(const void* node, const std::string& type, const std::string& label);
  void node_stopped(const void* node);
  int dock_attempts() const { return dock_attempts_; }

  // A module that has not answered for module_timeout_s (a module_dead
  // fault that acted this long without a break), as the hardware's bus
  // reports it: "module 1 has not answered for 1.50 s"; nullopt while every
  // module answers.
  std::optional<std::string> dead_module() const;
  // The bus's timeout (world/hardware BusClientOptions::module_timeout_s, 1.5 s).
  void set_module_timeout_s(double s) { module_timeout_s_ = s; }

 private:
  // Both joint commands: off by the encoder faults, held joints held.
  void forward_joints(const world::JointCommand& command) override;
  // An occurrence of a fault: it acts now; `id` tells occurrences apart
  // (impulses fire once each) and `began_s` is when this one began.
  struct Occurrence {
    long long id = 0;
    double began_s = 0;
  };
  std::optional<Occurrence> occurrence(const Fault& f) const;
  bool active(const Fault& f) const { return occurrence(f).has_value(); }
  bool any_active(const std::string& type) const;
  double encoder_bias(int joint) const;         // offset + drift, rad
  void send_joints();                           // the last joint command, with the held joints held
  void deliver(std::function<void()> command);  // now, or after the command latency
  void record_readings();                       // for the sensor latency
  double reading_delay_s(const Fault& f);

  const world::GroundTruth& truth_;
  const FaultPlan& plan_;
  int latch_commands_ = 0;
  int dock_attempts_ = 0;
  bool in_dock_ = false;
  struct Running {
    std::string type, label, name, state;  // state: of a state's tree, its state's name
    double since_s = 0;
    long long spell = 0;
  };
  std::map<const void*, Running> running_;
  long long spells_ = 0;
  std::vector<double> drift_rad_;  // encoder_drift accumulated, per fault
  std::map<int, double> held_at_;  // joint -> where it stopped (stalled or in a dead module)
  std::set<int> dead_joints_;      // those of a dead module: their encoders keep saying it
  std::map<std::size_t, double> dead_since_s_;  // module_dead fault index -> when it began acting
  double module_timeout_s_ = 1.5;
  std::optional<world::JointCommand> last_joints_;  // the skills' last one (inner's terms)
  std::map<std::size_t, long long> fired_;          // impulse fault index -> last occurrence fired
  std::optional<world::CameraFrame> frozen_;        // frozen_frame: the image it shows
  // Latencies.
  struct Pending {
    double due_s;
    std::function<void()> command;
  };
  std::deque<Pending> pending_;
  struct Reading {
    double available_s;
    Eigen::VectorXd q;
    double wheel;
  };
  std::deque<Reading> readings_;
  std::deque<std::pair<double, world::CameraFrame>> frames_;  // available_s, frame
  std::mt19937_64 latency_rng_;
};

// Tells a FaultyRobot which nodes run (for `during:` and dock attempts):
// add it to the tree's trace sinks.
class FaultNodeObserver final : public exec::TraceSink {
 public:
  explicit FaultNodeObserver(FaultyRobot& robot) : robot_(robot) {}
  void on_event(const exec::TraceEvent& event) override;

 private:
  FaultyRobot& robot_;
};

}  // namespace dock6d::tools
