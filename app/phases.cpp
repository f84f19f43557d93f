// Seconds by leaf node type from trace.jsonl, and `dock6d phases` (see
// phases.hpp).
#include "app/phases.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>

#include "app/batch.hpp"
#include "app/results.hpp"
#include "world/io/yaml_reader.hpp"

namespace dock6d::tools {

namespace fs = std::filesystem;

namespace {

// "/sequence/recover[0]/sequence/center[2]" -> "center".
std::string node_type(const std::string& path) {
  std::string last = path.substr(path.rfind('/') + 1);
  return last.substr(0, last.find('['));
}

struct TraceLine {
  double t_s;
  std::string node;
  bool running;  // RUNNING and not halted
};

std::vector<TraceLine> parse_trace(const std::string& text) {
  std::vector<TraceLine> lines;
  std::istringstream in(text);
  int number = 0;
  for (std::string line; std::getline(in, line);) {
    ++number;
    if (line.empty()) continue;
    try {
      const auto j = nlohmann::json::parse(line);
      const std::string node = j.at("node").get<std::string>();
      if (node.rfind("/safety/", 0) == 0) continue;
      lines.push_back(
          {j.at("t").get<double>(), node,
           j.at("status").get<std::string>() == "RUNNING" && !j.value("halted", false)});
    } catch (const std::exception& e) {
      throw std::runtime_error(fmt::format(
          "trace line {}: not a trace line (expected {{\"t\": ..., \"node\": ..., \"status\": "
          "...}}): {}",
          number, e.what()));
    }
  }
  return lines;
}

}  // namespace

NodeSeconds leaf_seconds(const std::string& trace_text, double end_s) {
  const std::vector<TraceLine> lines = parse_trace(trace_text);
  std::set<std::string> paths;
  for (const auto& l : lines) paths.insert(l.node);
  auto is_leaf = [&](const std::string& path) {
    const auto below = paths.lower_bound(path + "/");
    return below == paths.end() || below->rfind(path + "/", 0) != 0;
  };
  NodeSeconds seconds;
  auto add = [&](const std::string& type, double dt) {
    auto it = std::find_if(seconds.begin(), seconds.end(),
                           [&](const auto& e) { return e.first == type; });
    if (it == seconds.end()) it = seconds.insert(seconds.end(), {type, 0.0});
    it->second += dt;
  };
  std::map<std::string, double> running_since;
  for (const auto& l : lines) {
    if (!is_leaf(l.node)) continue;
    const auto it = running_since.find(l.node);
    if (l.running) {
      if (it == running_since.end()) running_since.emplace(l.node, l.t_s);
      continue;
    }
    // A leaf that ends without a RUNNING line first took no time (0 s).
    add(node_type(l.node), it == running_since.end() ? 0.0 : l.t_s - it->second);
    if (it != running_since.end()) running_since.erase(it);
  }
  for (const auto& [node, since] : running_since)
    add(node_type(node), std::max(0.0, end_s - since));
  return seconds;
}

namespace {

struct RunPhases {
  std::string row;
  NodeSeconds seconds;
  double sim_time_s;
};

RunPhases phases_of_run(const fs::path& run_dir, const RunSummary& s) {
  std::string row = s.scenario;
  if (!s.faults_file.empty()) row += " / " + fs::path(s.faults_file).stem().string();
  const fs::path trace = run_dir / "trace.jsonl";
  try {
    return {row,
            leaf_seconds(world::io::read_text_file(trace.string(), "trace.jsonl"), s.sim_time_s),
            s.sim_time_s};
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    throw std::runtime_error(what.rfind(trace.string(), 0) == 0 ? what
                                                                : trace.string() + ": " + what);
  }
}

bool counts(const RunSummary& s, const std::vector<std::string>& statuses) {
  return statuses.empty() ||
         std::find(statuses.begin(), statuses.end(), s.status) != statuses.end();
}

void runs_of_folder(const fs::path& folder, const std::vector<std::string>& statuses,
                    std::vector<RunPhases>& out) {
  if (fs::exists(folder / "results.jsonl")) {
    const BatchFolder batch = read_batch_folder(folder.string());
    for (std::size_t i = 0; i < batch.runs.size(); ++i)
      if (counts(batch.runs[i], statuses))
        out.push_back(phases_of_run(folder / batch.record.planned[i].dir, batch.runs[i]));
    return;
  }
  if (fs::exists(folder / "summary.json")) {
    const RunSummary s = read_summary_json((folder / "summary.json").string());
    if (counts(s, statuses)) out.push_back(phases_of_run(folder, s));
    return;
  }
  throw std::runtime_error(folder.string() +
                           ": neither a batch folder (results.jsonl) nor a run folder "
                           "(summary.json)");
}

}  // namespace

std::string phase_table(const std::vector<fs::path>& folders,
                        const std::vector<std::string>& statuses) {
  std::vector<RunPhases> runs;
  for (const auto& f : folders) runs_of_folder(f, statuses, runs);
  if (runs.empty()) throw std::runtime_error("no runs to table (none, or none with that --status)");
  // Columns: node types in the order they first ran; rows: in run order.
  std::vector<std::string> types, rows;
  for (const auto& r : runs) {
    if (std::find(rows.begin(), rows.end(), r.row) == rows.end()) rows.push_back(r.row);
    for (const auto& [type, s] : r.seconds)
      if (std::find(types.begin(), types.end(), type) == types.end()) types.push_back(type);
  }
  auto line = [&](const std::string& name, const std::vector<const RunPhases*>& of) {
    std::vector<double> sum(types.size(), 0.0);
    double total = 0, in_leaves = 0;
    for (const RunPhases* r : of) {
      total += r->sim_time_s;
      for (const auto& [type, s] : r->seconds) {
        sum[std::find(types.begin(), types.end(), type) - types.begin()] += s;
        in_leaves += s;
      }
    }
    const double n = static_cast<double>(of.size());
    std::string text = fmt::format("| {} | {} |", name, of.size());
    for (double s : sum) text += fmt::format(" {:.1f} |", s / n);
    return text + fmt::format(" {:.1f} | {:.1f} |\n", (total - in_leaves) / n, total / n);
  };
  std::string out = "| row | runs |";
  for (const auto& t : types) out += " " + t + " |";
  out += " between | run |\n|---|---:|";
  for (std::size_t i = 0; i < types.size() + 2; ++i) out += "---:|";
  out += "\n";
  std::vector<const RunPhases*> all;
  for (const auto& row : rows) {
    std::vector<const RunPhases*> of;
    for (const auto& r : runs)
      if (r.row == row) of.push_back(&r);
    out += line(row, of);
    all.insert(all.end(), of.begin(), of.end());
  }
  if (rows.size() > 1) out += line("**all**", all);
  return out;
}

int phases_main(const std::vector<std::string>& folders, const std::vector<std::string>& statuses) {
  for (const auto& s : statuses)
    if (s != "success" && s != "failure" && s != "error") {
      std::cerr << "dock6d phases: --status '" << s
                << "' is not a run status (expected success, failure or error)\n";
      return 2;
    }
  try {
    std::vector<fs::path> paths(folders.begin(), folders.end());
    const std::string table = phase_table(paths, statuses);
    std::cout << "Mean simulated seconds per leaf node type (a run's time in each node from "
                 "RUNNING to its end), by row:\n\n"
              << table;
    return 0;
  } catch (const std::runtime_error& e) {
    std::cerr << "dock6d phases: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace dock6d::tools
