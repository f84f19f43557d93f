// Traces of a run: a JSON line per status change, an in-memory record (for
// tests), an ASCII view of the tree with each node's last status, every
// node's tick counts, and a Graphviz DOT export.
//
// JSON line format (one object per line, keys in this order):
//   {"t":1.25,"node":"/sequence/wait[0]","status":"SUCCESS"}
//   {"t":2,"node":"/sequence/fail[1]","status":"FAILURE","reason":{"code":"target_lost","message":"...","node":"/sequence/fail[1]"}}
//   {"t":2,"node":"/sequence/wait[2]","status":"IDLE","halted":true}
// `t` is the tree clock's time in seconds, printed the shortest exact way,
// so a simulated run writes the same bytes every time.
#pragma once

#include <fstream>
#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "executive/node.hpp"

namespace dock6d::exec {

// One trace event as a JSON line (without the newline).
std::string trace_json(const TraceEvent& event);

// Writes every event as a JSON line to a stream it does not own.
class JsonlTraceWriter final : public TraceSink {
 public:
  explicit JsonlTraceWriter(std::ostream& out) : out_(&out) {}
  void on_event(const TraceEvent& event) override;

 private:
  std::ostream* out_;
};

// Writes the JSON lines to a file (truncated when opened), each flushed as
// it is written: a run that is killed leaves its trace complete to then.
class JsonlTraceFile final : public TraceSink {
 public:
  explicit JsonlTraceFile(const std::string& path);
  bool is_open() const { return out_.is_open(); }
  void on_event(const TraceEvent& event) override;
  // A line of the run loop itself (not a node of the tree), e.g. a safety
  // intervention: a JSON object with at least t, node and status.
  void write_line(const std::string& json);

 private:
  std::ofstream out_;
};

// Keeps the events in memory; what tests assert on.
class TraceRecorder final : public TraceSink {
 public:
  struct Entry {
    double t_s;
    std::string node;  // path
    Status status;
    bool halted;
    FailureReason reason;  // for FAILURE
  };
  void on_event(const TraceEvent& event) override;
  const std::vector<Entry>& entries() const { return entries_; }
  // "path STATUS" per event, "path FAILURE code" for failures, "path HALTED" for halts.
  std::vector<std::string> lines() const;
  // Same, but only for nodes whose path ends in `label` (e.g. "dock" or "dock[2]").
  std::vector<std::string> lines_for(const std::string& label) const;
  void clear() { entries_.clear(); }

 private:
  std::vector<Entry> entries_;
};

// The last event of every node in a JSONL trace (what `dock6d tree
// --trace` shows): node path -> its last status, halt and failure reason.
struct TraceStatus {
  Status status = Status::kIdle;
  bool halted = false;
  FailureReason reason;
  double t_s = 0;
};
using TraceStatuses = std::map<std::string, TraceStatus>;
// Reads a trace.jsonl. Throws std::runtime_error naming the file and line
// of a line that is not a trace event.
TraceStatuses read_trace_statuses(const std::string& path);
// The status of its name as a trace writes it (to_string: "IDLE",
// "RUNNING", "SUCCESS", "FAILURE"), or nullopt for any other text.
std::optional<Status> status_from_string(std::string_view name);

// The tree as indented ASCII, one node a line with its parameters and last status:
//   sequence                       FAILURE target_lost
//   |-- wait[0] duration_s=1       SUCCESS
//   `-- fail[1] code=target_lost   FAILURE target_lost: tag lost
std::string render_ascii(const Node& root);
// The same with the statuses of a recorded run (nodes not in it: IDLE).
std::string render_ascii(const Node& root, const TraceStatuses& statuses);

// Every node's tick counts (Node::counts), one JSON line per node in tree order:
//   {"node":"/reactive_fallback/check[0]","ticks":3,"running":0,"success":1,"failure":2,"halts":0}
// The trace shows status changes; this shows every tick (a condition that
// failed on three ticks in a row has "failure":3 here and one line there).
std::string counts_jsonl(const Node& root);

// The tree as a Graphviz digraph, nodes coloured by their last status.
std::string render_dot(const Node& root, const std::string& title = "mission",
                       const TraceStatuses* statuses = nullptr);

}  // namespace dock6d::exec
