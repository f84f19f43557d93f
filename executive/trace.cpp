// Trace writers and tree views (see trace.hpp).
#include "executive/trace.hpp"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

namespace dock6d::exec {

namespace {
std::string json_string(const std::string& s) { return nlohmann::json(s).dump(); }
}  // namespace

std::string trace_json(const TraceEvent& e) {
  std::string line = fmt::format(R"({{"t":{},"node":{},"status":"{}")", format_double(e.t_s),
                                 json_string(e.node->path()), to_string(e.status));
  if (e.status == Status::kFailure) {
    const FailureReason& r = e.node->failure();
    line += fmt::format(R"(,"reason":{{"code":{},"message":{},"node":{}}})", json_string(r.code),
                        json_string(r.message), json_string(r.node));
  }
  if (e.halted) line += R"(,"halted":true)";
  // What a node that succeeded wrote: each output's entry, typed and as
  // `dock6d` formats it (a located target's pose, a planned path).
  if (e.status == Status::kSuccess && !e.node->outputs().empty()) {
    std::string outputs;
    for (const auto& [name, key] : e.node->outputs()) {
      const Value* v = e.node->output_value(key);
      if (!v || v->empty()) continue;
      outputs += fmt::format(R"({}{}:{{"entry":{},"type":{},"value":{}}})",
                             outputs.empty() ? "" : ",", json_string(name), json_string(key),
                             json_string(std::string(v->type->name)), json_string(v->format()));
    }
    if (!outputs.empty()) line += R"(,"outputs":{)" + outputs + "}";
  }
  line += "}";
  return line;
}

void JsonlTraceWriter::on_event(const TraceEvent& event) { *out_ << trace_json(event) << '\n'; }

JsonlTraceFile::JsonlTraceFile(const std::string& path) : out_(path, std::ios::trunc) {}

void JsonlTraceFile::on_event(const TraceEvent& event) {
  out_ << trace_json(event) << '\n';
  out_.flush();
}

void JsonlTraceFile::write_line(const std::string& json) {
  out_ << json << '\n';
  out_.flush();
}

void TraceRecorder::on_event(const TraceEvent& e) {
  Entry entry{e.t_s, e.node->path(), e.status, e.halted, {}};
  if (e.status == Status::kFailure) entry.reason = e.node->failure();
  entries_.push_back(std::move(entry));
}

namespace {
std::string line_of(const TraceRecorder::Entry& e) {
  if (e.halted) return e.node + " HALTED";
  if (e.status == Status::kFailure) return fmt::format("{} FAILURE {}", e.node, e.reason.code);
  return fmt::format("{} {}", e.node, to_string(e.status));
}
bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}
}  // namespace

std::vector<std::string> TraceRecorder::lines() const {
  std::vector<std::string> out;
  for (const auto& e : entries_) out.push_back(line_of(e));
  return out;
}

std::vector<std::string> TraceRecorder::lines_for(const std::string& label) const {
  std::vector<std::string> out;
  for (const auto& e : entries_) {
    const std::string seg = e.node.substr(e.node.rfind('/') + 1);
    if (seg == label || (seg.rfind(label + "[", 0) == 0 && ends_with(seg, "]")))
      out.push_back(line_of(e));
  }
  return out;
}

namespace {

// A node's status as shown: its own, or the recorded run's when given.
TraceStatus shown(const Node& n, const TraceStatuses* statuses) {
  if (!statuses) return {n.last_status(), n.halted(), n.failure(), 0};
  const auto it = statuses->find(n.path());
  return it == statuses->end() ? TraceStatus{} : it->second;
}

std::string status_text(const Node& n, const TraceStatuses* statuses = nullptr) {
  const TraceStatus st = shown(n, statuses);
  if (st.halted) return "HALTED";
  std::string s(to_string(st.status));
  if (st.status == Status::kFailure && !st.reason.empty()) {
    s += " " + st.reason.code;
    if (!st.reason.message.empty() && st.reason.node == n.path()) s += ": " + st.reason.message;
  }
  return s;
}

void collect(const Node& n, const std::string& prefix, const std::string& child_prefix,
             std::vector<std::pair<std::string, const Node*>>& rows) {
  std::string text = prefix + n.label();
  if (!n.summary().empty()) text += " " + n.summary();
  rows.emplace_back(std::move(text), &n);
  const auto& kids = n.children();
  for (std::size_t i = 0; i < kids.size(); ++i) {
    const bool last = i + 1 == kids.size();
    collect(*kids[i], child_prefix + (last ? "`-- " : "|-- "),
            child_prefix + (last ? "    " : "|   "), rows);
  }
}

}  // namespace

namespace {
std::string ascii(const Node& root, const TraceStatuses* statuses) {
  std::vector<std::pair<std::string, const Node*>> rows;
  collect(root, "", "", rows);
  std::size_t width = 0;
  for (const auto& [t, n] : rows) width = std::max(width, t.size());
  std::string out;
  for (const auto& [t, n] : rows)
    out += fmt::format("{:<{}}  {}\n", t, width, status_text(*n, statuses));
  return out;
}
}  // namespace

std::string render_ascii(const Node& root) { return ascii(root, nullptr); }
std::string render_ascii(const Node& root, const TraceStatuses& statuses) {
  return ascii(root, &statuses);
}

std::optional<Status> status_from_string(std::string_view name) {
  for (const Status s : {Status::kIdle, Status::kRunning, Status::kSuccess, Status::kFailure})
    if (to_string(s) == name) return s;
  return std::nullopt;
}

TraceStatuses read_trace_statuses(const std::string& path) {
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error(path +
                             ": cannot open the trace (expected a trace.jsonl from dock6d run)");
  TraceStatuses out;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    const auto bad = [&](const std::string& what) {
      return std::runtime_error(
          fmt::format("{}:{}:1: {} (expected a trace event such as "
                      "{{\"t\":1.5,\"node\":\"/sequence\",\"status\":\"SUCCESS\"}})",
                      path, number, what));
    };
    nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.is_object()) throw bad("not a JSON object");
    if (!j.contains("node") || !j["node"].is_string() || !j.contains("status") ||
        !j["status"].is_string())
      throw bad("no \"node\" and \"status\" strings");
    TraceStatus st;
    const std::string status = j["status"].get<std::string>();
    const std::optional<Status> named = status_from_string(status);
    if (!named) throw bad("unknown status '" + status + "'");
    st.status = *named;
    st.halted = j.value("halted", false);
    if (j.contains("t") && j["t"].is_number()) st.t_s = j["t"].get<double>();
    if (j.contains("reason") && j["reason"].is_object()) {
      const auto& r = j["reason"];
      st.reason.code = r.value("code", "");
      st.reason.message = r.value("message", "");
      st.reason.node = r.value("node", "");
    }
    out[j["node"].get<std::string>()] = std::move(st);
  }
  return out;
}

namespace {
void counts_of(const Node& n, std::string& out) {
  const TickCounts& c = n.counts();
  out += fmt::format(R"({{"node":{},"ticks":{},"running":{},"success":{},"failure":{},"halts":{}}})"
                     "\n",
                     json_string(n.path()), c.ticks, c.running, c.successes, c.failures, c.halts);
  for (const auto& k : n.children()) counts_of(*k, out);
}
}  // namespace

std::string counts_jsonl(const Node& root) {
  std::string out;
  counts_of(root, out);
  return out;
}

namespace {

std::string dot_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out;
}

void dot_nodes(const Node& n, int& next, std::string& out, const TraceStatuses* statuses) {
  const int id = next++;
  const char* fill = "white";
  const TraceStatus st = shown(n, statuses);
  switch (st.status) {
    case Status::kSuccess:
      fill = "palegreen";
      break;
    case Status::kFailure:
      fill = "salmon";
      break;
    case Status::kRunning:
      fill = "lightyellow";
      break;
    case Status::kIdle:
      break;
  }
  if (st.halted) fill = "lightgrey";
  std::string label = n.label();
  if (!n.summary().empty()) label += "\\n" + dot_escape(n.summary());
  out += fmt::format("  n{} [label=\"{}\\n{}\", fillcolor={}];\n", id, label,
                     dot_escape(status_text(n, statuses)), fill);
  for (const auto& c : n.children()) {
    const int child = next;
    dot_nodes(*c, next, out, statuses);
    out += fmt::format("  n{} -> n{};\n", id, child);
  }
}

}  // namespace

std::string render_dot(const Node& root, const std::string& title, const TraceStatuses* statuses) {
  std::string out = fmt::format("digraph \"{}\" {{\n", dot_escape(title));
  out += "  node [shape=box, style=\"rounded,filled\", fontname=\"Helvetica\"];\n";
  int next = 0;
  dot_nodes(root, next, out, statuses);
  out += "}\n";
  return out;
}

}  // namespace dock6d::exec
