// The replay viewer (`dock6d view`): a web page that replays a run from the
// files `dock6d run --out` leaves (summary.json, trace.jsonl, telemetry.csv,
// video.mp4), and an index page for a batch folder (results.csv, runs/).
//
// Easiest path:
//   const std::string page = write_replay(dir, {});   // a run or a batch folder
//
// The pages work offline from file://: the HTML, CSS and JavaScript come from
// app/replay/web/ (embedded in the binary at build time), the run's data is
// embedded in the page as JSON, and three.js (Debian's libjs-three, classic
// build) is copied beside the page; nothing is fetched at view time.
//
// The page draws the arm by forward kinematics in JavaScript from the chain
// the C++ side exports (ChainKinematics::steps(): per-joint fixed transforms,
// each joint a rotation about its local z), so the 3D arm follows
// telemetry's joint angles the way world/kinematics computes them.
#pragma once

#include <stdexcept>
#include <string>

namespace dock6d::tools {

// Bad input for the viewer (a folder that is not a run or a batch, a
// malformed file); what() names the file.
class ReplayError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ReplayOptions {
  std::string world;      // world file the runs used; empty: data_dir()'s worlds/default.yaml
  std::string scenarios;  // scenario file (the target's placement); empty: its table1.yaml
  std::string web_dir;    // page files folder; empty: the ones built in (app/replay/web)
  std::string three_dir = "/usr/share/javascript/three";  // libjs-three
};

// True when `dir` holds a run (summary.json or telemetry.csv).
bool is_run_dir(const std::string& dir);
// True when `dir` holds a batch (results.csv).
bool is_batch_dir(const std::string& dir);

// Writes RUN_DIR/replay.html (and three.js beside it, or `assets_rel`: the
// folder holding them relative to the page, when a batch shares one copy).
// Returns the page's path. Throws ReplayError.
std::string write_run_replay(const std::string& run_dir, const ReplayOptions& options,
                             const std::string& assets_rel = "");

// Writes BATCH_DIR/index.html (Table I with success bars, failures by
// reason, each run linked to its replay) and every run's replay.html.
// Returns the index's path. Throws ReplayError.
std::string write_batch_index(const std::string& batch_dir, const ReplayOptions& options);

// A run or a batch folder: whichever it is. Throws ReplayError.
std::string write_replay(const std::string& dir, const ReplayOptions& options);

// Serves `root` over HTTP on 127.0.0.1:port (GET only, files under root)
// until SIGINT/SIGTERM. Returns 0, or 2 when the port cannot be bound.
int serve_folder(const std::string& root, int port, const std::string& page);

}  // namespace dock6d::tools
