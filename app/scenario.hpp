// Scenario files: where the target lies, where the rig starts, which noise
// profile the world uses, how many runs and from which seed. The keys of
// DESIGN.md section 4 are a contract (name, category, target{position_m,
// rpy_deg}, rig_start_deg, noise, runs, seed); this file extends them:
//
//   scenarios:
//     - name: C-3 back            # unique in the file; `S.yaml#C-3 back` picks it
//       category: C-3
//       setting: back             # Table I's second column (default: name minus category)
//       target: {position_m: [0.62, 0.0, 0.0], rpy_deg: [0, 25, 0]}
//       on_wedge: true            # the target rests on a wedge it falls off if pushed
//       wedge_angle_deg: 25
//       wedge_footprint_m: [0.10, 0.16]  # wedge length along the rise, width (default: the
//       world's) rig_start_deg: 3.0 arm_start_deg: [81.3, 0, -81.3, -81.3, 0, 81.3]   # search pose
//       (default: the world's) noise: ideal              # or hardware_like, or {profile:
//       hardware_like, term: value, ...}
//                                 # (`base:` is accepted for `profile:`, as the world file says it)
//       runs: 10
//       seed: 1
//       time_limit_s: 240         # simulated seconds before the run is stopped (timeout)
//     - name: C-4
//       category: C-4
//       random_from: [C-1 near, C-3 back]   # a placement drawn per seed from these rows,
//       random_rig_offset_deg: [40, 320]    # moved around the circle by this much
//       jitter: {position_m: 0.008, yaw_deg: 4, rig_start_deg: 1.5}
//         # per seed: the target moved uniformly within +-position_m in table x
//         # and y, turned within +-yaw_deg about the vertical (a wedge with it),
//         # the rig started within +-rig_start_deg of rig_start_deg (default:
//         # no jitter, the placement as written)
//     - name: two modules
//       category: twice
//       targets:                  # several target modules, each with its own tag id (unique)
//         - {tag_id: 0, position_m: [0.5, 0.0, 0.0]}   # the first: as `target` (jitter moves it)
//         - {tag_id: 1, position_m: [0.37, -0.34, 0.0], rpy_deg: [0, 0, -43]}
//         # (not with `target`, `on_wedge` or `random_from` in the same row; the wedge keys go
//         # in the first entry; two footprints must not overlap)
//
// A `defaults:` mapping at the top level gives values for keys a scenario
// leaves out. Every problem in a file is reported, each as
// `file:line:column: what is wrong (expected ...)`.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace dock6d::tools {

// Thrown for a bad scenario file or selection; what() holds one
// `file:line:column: ...` line per problem.
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TargetPlacement {
  Eigen::Vector3d position_m = Eigen::Vector3d(0.5, 0.0, 0.0);  // table frame
  // Orientation R = Rz(yaw) * Ry(pitch) * Rx(roll), in degrees.
  Eigen::Vector3d rpy_deg = Eigen::Vector3d::Zero();
};

// The noise the world runs with: a named profile of the world file, with
// optional term overrides (a mapping in the scenario file).
struct NoiseSpec {
  std::string profile = "ideal";
  std::map<std::string, double> terms;  // overrides of the profile's terms
};

// One module of a `targets:` list: its tag and its placement (the first may
// stand on a wedge: Scenario::on_wedge and the wedge keys say so).
struct ScenarioTarget {
  int tag_id = 0;
  TargetPlacement placement;
};

// Placement variation: half-widths of uniform draws made per seed (zero: none).
struct PlacementJitter {
  double position_m = 0.0;     // target x and y, each within +-position_m
  double yaw_deg = 0.0;        // target (and wedge) turn about the vertical
  double rig_start_deg = 0.0;  // rig start angle
  bool any() const { return position_m > 0 || yaw_deg > 0 || rig_start_deg > 0; }
};

struct Scenario {
  std::string name;
  std::string category;
  std::string setting;
  TargetPlacement target;
  double rig_start_deg = 0.0;
  NoiseSpec noise;
  int runs = 10;
  std::uint64_t seed = 1;
  bool on_wedge = false;
  double wedge_angle_deg = 25.0;
  // The wedge's footprint (length along the rise, width); zero: the world's.
  Eigen::Vector2d wedge_footprint_m = Eigen::Vector2d::Zero();
  double time_limit_s = 240.0;
  // The arm's joint angles at the start (the search pose); empty: the world's.
  std::vector<double> arm_start_deg;
  // C-4: non-empty means "draw the placement per seed from these rows".
  std::vector<std::string> random_from;
  double random_rig_offset_min_deg = 40.0;
  double random_rig_offset_max_deg = 320.0;
  PlacementJitter jitter;
  // A `targets:` list (a world of several target modules): [0] is also
  // `target` (and the wedge keys); empty: the world's targets, the first
  // moved to `target`.
  std::vector<ScenarioTarget> targets;

  std::string file;  // where it came from, for messages
  int line = 0;
};

struct ScenarioFile {
  std::string path;
  std::vector<Scenario> scenarios;
  const Scenario* find(const std::string& name) const;
};

// A scenario made concrete for one seed: a random row resolved to a
// placement, a wedge, a rig start.
struct ResolvedScenario {
  Scenario scenario;       // the row as written (random_from kept)
  std::string drawn_from;  // for a random row: the row its placement came from
  TargetPlacement target;
  bool on_wedge = false;
  double wedge_angle_deg = 0.0;
  Eigen::Vector2d wedge_footprint_m = Eigen::Vector2d::Zero();  // zero: the world's
  double rig_start_deg = 0.0;
  std::vector<double> arm_start_deg;  // empty: the world's
  std::uint64_t seed = 1;
  // The row's `targets:` list with [0] at `target` (jitter moves only the
  // first); empty: the world's.
  std::vector<ScenarioTarget> targets;
};

// Loads and checks a scenario file. Throws ScenarioError listing every
// problem.
ScenarioFile load_scenario_file(const std::string& path);
// Parses scenario YAML text (path is used for messages only).
ScenarioFile parse_scenario_text(const std::string& text, const std::string& path);

// `S.yaml` or `S.yaml#NAME`: splits the selection.
struct ScenarioSelection {
  std::string path;
  std::string name;  // empty: the file's only scenario
};
// Throws ScenarioError when no file comes before the "#".
ScenarioSelection parse_scenario_selection(const std::string& spec);

// Loads the file and picks the named scenario (or the only one). Throws
// ScenarioError naming the choices when the name is missing or unknown.
Scenario select_scenario(const std::string& spec);
Scenario select_scenario(const ScenarioFile& file, const std::string& name);

// Makes a scenario concrete for `seed`: for a random row (random_from), the
// placement of one of the named rows, rotated about the pivot (the table's z
// axis) by a seeded offset so that the rig has to search the circle for it;
// then, for a row with `jitter`, the target and the rig start moved by draws
// from a stream of their own (a row without jitter resolves exactly as it
// did before the key existed). Deterministic for (file, scenario, seed).
ResolvedScenario resolve_scenario(const ScenarioFile& file, const Scenario& scenario,
                                  std::uint64_t seed);

}  // namespace dock6d::tools
