// Where a mission's time goes: the simulated seconds each leaf node of the
// tree ran (from its RUNNING to its SUCCESS, FAILURE or halt), read from a
// run's trace.jsonl and summed by node type, and `dock6d phases`, which
// tables them by scenario row over a batch (docs/outputs.md, "dock6d
// phases"). For a docking mission the leaves are its phases: search,
// center, locate, plan_dock, view_target (the second look), execute (the
// transit), dock (approach and latch), lift, and stow (backing out between
// attempts).
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace dock6d::tools {

// Seconds a node type's leaves ran, in the order the types first ran.
using NodeSeconds = std::vector<std::pair<std::string, double>>;

// The leaf nodes' running time in one trace.jsonl's text, by node type (a
// node path's last step without its [index]: "/sequence/center[2]" is
// "center"). A node is a leaf when no other path in the trace lies below
// it; the safety envelope's lines (/safety/...) are not nodes. A node still
// RUNNING at the end of the trace ran until end_s (the run's sim_time_s).
// Leaves that run side by side (a parallel's children) each count. Throws
// std::runtime_error naming the line on a line that is not a trace line.
NodeSeconds leaf_seconds(const std::string& trace_text, double end_s);

// The table `dock6d phases` prints: for each scenario row of the batch
// folders (or run folders) given, in the order the runs are listed, the
// mean seconds per leaf node type over the row's runs, the rest of the run
// (`between`: ticks in no leaf) and the mean run length, in Markdown. Only
// runs whose status is in `statuses` count ("success", "failure", "error";
// empty: all). A batch folder is read with read_batch_folder (app/batch.hpp:
// finished, its runs where batch.json says). Throws std::runtime_error
// naming the file on a folder that is neither a batch (results.jsonl) nor a
// run (summary.json), or a batch that read_batch_folder refuses.
std::string phase_table(const std::vector<std::filesystem::path>& folders,
                        const std::vector<std::string>& statuses = {});

// `dock6d phases DIR... [--status S]`: prints phase_table; 2 on bad input.
int phases_main(const std::vector<std::string>& folders, const std::vector<std::string>& statuses);

}  // namespace dock6d::tools
