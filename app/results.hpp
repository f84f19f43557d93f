// Result files of `dock6d run` and `dock6d batch` (DESIGN.md section 4, a
// contract): summary.json and telemetry.csv of one run, results.csv (one row
// a run) and summary.md (Table I of the paper) of a batch.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <fstream>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "app/evaluator.hpp"

namespace dock6d::tools {

// The outcome of one run. status: success | failure | error (the program
// itself went wrong).
struct RunSummary {
  std::string mission;
  std::string scenario;
  std::string category;
  std::string setting;
  std::uint64_t seed = 0;
  std::optional<std::uint64_t> build_seed;  // written when given or the robot has build errors
  std::string status = "error";
  std::string failure_reason;   // empty on success
  std::string failure_message;  // human-readable detail
  double sim_time_s = 0;
  double wall_time_s = 0;
  bool docked = false;
  bool lifted = false;
  double dock_error_mm = -1;  // -1: not measured
  double dock_error_deg = -1;
  double time_to_dock_s = -1;  // simulated time of the latch; -1: never latched
  // Aggregation (docs/outputs.md): modules the arm grew by, its joints at the
  // end, and the time per phase (Verdict::phase_times_s: search_dock_k,
  // lift_aggregate_k, after_last_aggregate), simulated seconds.
  int modules_aggregated = 0;
  int final_dof = 0;
  std::vector<std::pair<std::string, double>> phase_times_s;
  std::string drawn_from;    // C-4: the row the placement was drawn from
  bool interrupted = false;  // stopped by SIGINT/SIGTERM
  // The evaluator's unsafe verdict from ground truth (app/evaluator.hpp
  // UnsafeJudge): a joint or the wheel past its limit, the rig past its
  // speed limit, the target knocked over, the arm pressing on it unlatched.
  bool unsafe = false;
  std::vector<std::string> unsafe_reasons;  // "<kind>: <what> (first at t = ... s)"
  // How the run was made (docs/outputs.md): enough to make it again.
  std::string mission_file;   // the mission path as given
  std::string tree_hash;      // provenance.hpp tree_hash; empty: not loaded
  std::string world_file;     // the world file used (a default is written out)
  std::string scenario_file;  // the scenario file; `scenario` is the row
  std::string noise;          // the active noise profile's name
  std::vector<std::pair<std::string, double>> noise_terms;  // its terms by name
  std::string faults_file;                                  // empty: none
  std::string calibration_file;  // empty: none (nominal camera and chain)
  // What the skills were given against the drawn build (sim runs of a robot
  // with build errors, or with a calibration file).
  std::optional<CalibrationError> calibration_error;
  std::string dock6d_version;
  std::string git_commit;
  std::string build_type;
  std::string video_codec;  // fourcc of video.mp4 (avc1: H.264, mp4v: MPEG-4 Part 2); "": none
};

// Writes summary.json (atomically: a temporary file renamed into place, so a
// reader never sees half a file).
void write_summary_json(const std::string& path, const RunSummary& s);
// Reads a summary.json written by write_summary_json. Throws
// std::runtime_error on a missing or malformed file.
RunSummary read_summary_json(const std::string& path);
// The same keys as one line of JSON (no newline), for a batch's
// results.jsonl, and back; summary_from_json_line throws std::runtime_error
// on a line that is not a JSON object.
std::string summary_json_line(const RunSummary& s);
RunSummary summary_from_json_line(const std::string& line);

// telemetry.csv: t, rig angle, wheel speed, joint angles, blob error.
class TelemetryWriter {
 public:
  // Opens path and writes the header for `dof` joints. A chain that grows
  // (aggregation) gets its new joints in extra columns declared up front by
  // max_dof; rows with fewer joints leave them empty.
  bool open(const std::string& path, int max_dof);
  // dock_offset_m: the target dock's centre in the end dock's frame (ground
  // truth: x, y across the face, z out of it), for reading how far off an
  // approach came in.
  void row(double t_s, double rig_angle_rad, double wheel_speed_rad_s,
           const Eigen::VectorXd& joints_rad, double blob_error_px,
           const Eigen::Vector3d& dock_offset_m);
  void close();
  bool is_open() const { return out_.is_open(); }

 private:
  std::ofstream out_;
  int max_dof_ = 0;
};

// The columns of results.csv, in order (the first eleven are the contract).
const std::vector<std::string>& results_csv_columns();
std::string results_csv_header();
std::string results_csv_row(const RunSummary& s);
// Writes results.csv, rows in the order given.
void write_results_csv(const std::string& path, const std::vector<RunSummary>& runs);

// One row of Table I: a scenario's runs.
struct TableRow {
  std::string category;
  std::string setting;
  int runs = 0;
  int successes = 0;
  double mean_time_to_dock_s = -1;  // over successful runs
  // Dock error at the latch over the runs that latched (-1: none did).
  double median_dock_error_mm = -1, max_dock_error_mm = -1;
  double median_dock_error_deg = -1, max_dock_error_deg = -1;
  std::vector<std::pair<std::string, int>> failures;  // reason, count (sorted by reason)
};

// Groups runs into rows in order of first appearance of their scenario.
std::vector<TableRow> table_rows(const std::vector<RunSummary>& runs);
// summary.md: a title, the command that made it, how the runs were made
// (the provenance fields of the first run, and any that differ between runs),
// and the table.
std::string summary_markdown(const std::string& title, const std::string& command,
                             const std::vector<RunSummary>& runs);

// The files a run writes into --out (summary.json's temporary too).
const std::vector<std::string>& run_output_files();
// Removes them from `dir` (a run into a folder that holds an older run's
// results starts clean: no old trace beside a new summary). Other files stay.
void clear_run_outputs(const std::string& dir);

// A CSV field, quoted when it must be.
std::string csv_field(const std::string& s);

}  // namespace dock6d::tools
