// `dock6d tree MISSION [--format ascii|dot] [--trace RUN/trace.jsonl]`: the
// mission's tree as loaded, or with the last status of every node in a
// recorded run (the trace.jsonl that `dock6d run --out` writes) and, in the
// ASCII view, each node's counts over the run (ticks, RUNNING, SUCCESS,
// FAILURE, halts) from the counts.jsonl beside the trace; without one, the
// SUCCESS and FAILURE counts come from the trace's status changes.
//
// The run's summary.json beside the trace names the mission it ran
// (mission_file, tree_hash): a trace of another tree is refused (exit 2).
#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/provenance.hpp"
#include "app/results.hpp"
#include "executive/loader.hpp"
#include "executive/trace.hpp"
#include "tools/cli/command.hpp"
#include "tools/cli/mission_registry.hpp"

namespace dock6d::cli {
namespace {

namespace fs = std::filesystem;

struct TreeArgs {
  std::string mission;
  std::string format = "ascii";
  std::string trace;
};

struct NodeCounts {
  long ticks = -1;  // -1: not known (counted from the trace)
  long running = -1, successes = 0, failures = 0, halts = 0;
};

// counts.jsonl (executive/trace.hpp counts_jsonl) by node path. Throws on a
// malformed line.
std::map<std::string, NodeCounts> read_counts(const std::string& path) {
  std::map<std::string, NodeCounts> out;
  std::ifstream in(path);
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("node") || !j["node"].is_string())
      throw std::runtime_error(fmt::format(
          "{}:{}:1: not a node's counts (expected a line of counts.jsonl from dock6d run)", path,
          number));
    NodeCounts c;
    c.ticks = j.value("ticks", 0L);
    c.running = j.value("running", 0L);
    c.successes = j.value("success", 0L);
    c.failures = j.value("failure", 0L);
    c.halts = j.value("halts", 0L);
    out[j["node"].get<std::string>()] = c;
  }
  return out;
}

// SUCCESS and FAILURE counts from the trace's status changes (a node that
// ends the same way twice in a row without being reset shows once).
std::map<std::string, NodeCounts> counts_from_trace(const std::string& path) {
  std::map<std::string, NodeCounts> out;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("node")) continue;
    NodeCounts& c = out[j["node"].get<std::string>()];
    const std::string status = j.value("status", "");
    if (status == "SUCCESS") ++c.successes;
    if (status == "FAILURE") ++c.failures;
    if (j.value("halted", false)) ++c.halts;
  }
  return out;
}

std::string counts_text(const NodeCounts* c) {
  if (!c) return "-";
  if (c->ticks < 0)
    return fmt::format("success {} failure {} halts {}", c->successes, c->failures, c->halts);
  return fmt::format("ticks {} running {} success {} failure {} halts {}", c->ticks, c->running,
                     c->successes, c->failures, c->halts);
}

void preorder(const exec::Node& n, std::vector<const exec::Node*>& out) {
  out.push_back(&n);
  for (const auto& k : n.children()) preorder(*k, out);
}

// The ASCII view with each node's counts after its status, aligned.
std::string with_counts(const std::string& ascii, const exec::Node& root,
                        const std::map<std::string, NodeCounts>& counts) {
  std::vector<const exec::Node*> nodes;
  preorder(root, nodes);
  std::vector<std::string> lines;
  std::stringstream in(ascii);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  if (lines.size() != nodes.size()) return ascii;  // one line a node, or no counts
  std::size_t width = 0;
  for (const auto& l : lines) width = std::max(width, l.size());
  std::string out;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto it = counts.find(nodes[i]->path());
    out += fmt::format("{:<{}}  {}\n", lines[i], width,
                       counts_text(it == counts.end() ? nullptr : &it->second));
  }
  return out;
}

// Exit 2 (and why) when the run beside the trace ran another tree.
bool trace_matches(const std::string& trace, const std::string& mission, const exec::Node& root) {
  const fs::path summary = fs::path(trace).parent_path() / "summary.json";
  if (!fs::exists(summary)) {
    std::cerr << "dock6d tree: warning: no summary.json beside " << trace
              << ": cannot check that the trace is of " << mission << "\n";
    return true;
  }
  const tools::RunSummary s = tools::read_summary_json(summary.string());
  if (s.tree_hash.empty()) {
    std::cerr << "dock6d tree: warning: " << summary.string()
              << " records no tree_hash (an older run): cannot check that the trace is of "
              << mission << "\n";
    return true;
  }
  const std::string hash = tools::tree_hash(root);
  if (s.tree_hash == hash) return true;
  std::cerr << fmt::format(
      "{}:1:1: the trace is of mission {} (tree hash {}, {}), not of {} (tree hash {}) "
      "(expected a trace recorded by `dock6d run {} --out DIR`)\n",
      trace, s.mission_file.empty() ? s.mission : s.mission_file, s.tree_hash, summary.string(),
      mission, hash, mission);
  return false;
}

int run_tree(const TreeArgs& a) {
  const exec::Registry registry = make_mission_registry();
  const exec::LoadResult r = exec::load_mission_file(a.mission, registry);
  if (!r.ok()) {
    std::cerr << r.report();
    return kExitBadInput;
  }
  exec::TraceStatuses statuses;
  std::map<std::string, NodeCounts> counts;
  if (!a.trace.empty()) {
    try {
      statuses = exec::read_trace_statuses(a.trace);
      if (!trace_matches(a.trace, a.mission, r.tree->root())) return kExitBadInput;
      const fs::path counts_file = fs::path(a.trace).parent_path() / "counts.jsonl";
      counts =
          fs::exists(counts_file) ? read_counts(counts_file.string()) : counts_from_trace(a.trace);
    } catch (const std::exception& e) {
      std::cerr << e.what() << "\n";
      return kExitBadInput;
    }
  }
  const exec::TraceStatuses* shown = a.trace.empty() ? nullptr : &statuses;
  if (a.format == "dot")
    std::cout << exec::render_dot(r.tree->root(), r.tree->mission(), shown);
  else if (shown)
    std::cout << with_counts(exec::render_ascii(r.tree->root(), *shown), r.tree->root(), counts);
  else
    std::cout << exec::render_ascii(r.tree->root());
  return kExitSuccess;
}

const Command tree_cmd{
    "tree", "Print a mission's tree (ASCII or Graphviz DOT)", [](CLI::App& sub) {
      auto a = std::make_shared<TreeArgs>();
      sub.add_option("mission", a->mission, "mission file")->required();
      sub.add_option("--format", a->format, "ascii or dot")->check(CLI::IsMember({"ascii", "dot"}));
      sub.add_option("--trace", a->trace,
                     "show each node's last status and counts from a run's trace.jsonl "
                     "(dock6d run --out); the run must be of this mission");
      return [a] { return run_tree(*a); };
    }};

}  // namespace
}  // namespace dock6d::cli
