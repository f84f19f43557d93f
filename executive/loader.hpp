// The mission loader: YAML in, Tree out, every check done before the first
// tick. The schema is documented in missions/README.md.
//
// Every problem found is reported (not just the first), each as
//   file:line:column: what is wrong (expected ...)
// with a did-you-mean for misspelt node types, parameters and state names.
// Checked: malformed YAML, unknown node types, unknown/missing/duplicate
// parameters, wrong types, bad values (the declared checks), references
// that nothing in their scope provides, reference/parameter type mismatches,
// child counts, state machine transitions, subtree include cycles and
// unreadable includes, nesting deeper than max_depth, more than max_nodes.
// No input makes it crash or hang (tests/fuzz/mission_loader_fuzz.cpp).
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "executive/registry.hpp"
#include "executive/tree.hpp"

namespace dock6d::exec {

struct Diagnostic {
  std::string file;
  int line = 1;    // 1-based
  int column = 1;  // 1-based
  std::string message;
  // "file:line:column: message"
  std::string to_string() const;
};

struct LoadOptions {
  // Deepest nesting of nodes, counting through subtrees.
  int max_depth = 64;
  // Most nodes in one mission, counting every included file.
  std::size_t max_nodes = 10000;
  // Reads a file by path; nullopt if it cannot. Default: regular files up to 1 MiB.
  std::function<std::optional<std::string>(const std::string& path)> read_file;
};

struct LoadResult {
  std::unique_ptr<Tree> tree;  // null if there were diagnostics
  std::vector<Diagnostic> diagnostics;
  bool ok() const { return tree != nullptr; }
  // The diagnostics, one per line.
  std::string report() const;
};

LoadResult load_mission_file(const std::string& path, const Registry& registry,
                             const LoadOptions& options = {});
// `file` names the text in diagnostics; subtree files are resolved relative to its folder.
LoadResult load_mission_text(const std::string& text, const std::string& file,
                             const Registry& registry, const LoadOptions& options = {});

// The closest of `candidates` to `word` if it is a plausible misspelling, else "".
std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace dock6d::exec
