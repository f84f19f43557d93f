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
  line += "}";
  return line;
}

void JsonlTraceWriter::on_event(const TraceEvent& event) { *out_ << trace_json(event) << '\n'; }

JsonlTraceFile::JsonlTraceFile(const std::string& path) : out_(path, std::ios::trunc) {}

void JsonlTraceFile::on_event(const TraceEvent& event) { out_ << trace_json(event) << '\n'; }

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

std::string status_text(const Node& n) {
  if (n.halted()) return "HALTED";
  std::string s(to_string(n.last_status()));
  if (n.last_status() == Status::kFailure && !n.failure().empty()) {
    s += " " + n.failure().code;
    if (!n.failure().message.empty() && n.failure().node == n.path()) s += ": " + n.failure().message;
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
    collect(*kids[i], child_prefix + (last ? "`-- " : "|-- "), child_prefix + (last ? "    " : "|   "),
            rows);
  }
}

}  // namespace

std::string render_ascii(const Node& root) {
  std::vector<std::pair<std::string, const Node*>> rows;
  collect(root, "", "", rows);
  std::size_t width = 0;
  for (const auto& [t, n] : rows) width = std::max(width, t.size());
  std::string out;
  for (const auto& [t, n] : rows)
    out += fmt::format("{:<{}}  {}\n", t, width, status_text(*n));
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

void dot_nodes(const Node& n, int& next, std::string& out) {
  const int id = next++;
  const char* fill = "white";
  switch (n.last_status()) {
    case Status::kSuccess: fill = "palegreen"; break;
    case Status::kFailure: fill = "salmon"; break;
    case Status::kRunning: fill = "lightyellow"; break;
    case Status::kIdle: break;
  }
  if (n.halted()) fill = "lightgrey";
  std::string label = n.label();
  if (!n.summary().empty()) label += "\\n" + dot_escape(n.summary());
  out += fmt::format("  n{} [label=\"{}\\n{}\", fillcolor={}];\n", id, label,
                     dot_escape(status_text(n)), fill);
  for (const auto& c : n.children()) {
    const int child = next;
    dot_nodes(*c, next, out);
    out += fmt::format("  n{} -> n{};\n", id, child);
  }
}

}  // namespace

std::string render_dot(const Node& root, const std::string& title) {
  std::string out = fmt::format("digraph \"{}\" {{\n", dot_escape(title));
  out += "  node [shape=box, style=\"rounded,filled\", fontname=\"Helvetica\"];\n";
  int next = 0;
  dot_nodes(root, next, out);
  out += "}\n";
  return out;
}

}  // namespace dock6d::exec
