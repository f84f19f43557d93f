// The mission loader (see loader.hpp and missions/README.md).
//
// One pass over the YAML checks and builds at once: a node whose own
// parameters or children have problems is not built, but its children are
// still checked so that every problem is reported. References are checked
// at the end of each file, once every output of the file is known.
#include "executive/loader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace dock6d::exec {

std::string Diagnostic::to_string() const {
  return fmt::format("{}:{}:{}: {}", file, line, column, message);
}

std::string LoadResult::report() const {
  std::string out;
  for (const auto& d : diagnostics) out += d.to_string() + "\n";
  return out;
}

namespace {

// Optimal string alignment distance: insertions, deletions, substitutions
// and adjacent transpositions each cost one, so the common typo "wiat" is
// one edit from "wait" (plain Levenshtein calls it two, tying with "lift").
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev2(b.size() + 1), prev(b.size() + 1), row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      row[j] =
          std::min({prev[j] + 1, row[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        row[j] = std::min(row[j], prev2[j - 2] + 1);
    }
    std::swap(prev2, prev);
    std::swap(prev, row);
  }
  return prev[b.size()];
}

}  // namespace

std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates) {
  if (word.size() > 64) return {};
  std::string best;
  std::size_t best_d = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const auto& c : candidates) {
    if (c.size() > 64) continue;
    const std::size_t d = edit_distance(word, c);
    if (d < best_d) best_d = d, best = c;
  }
  return best;
}

namespace {

namespace fs = std::filesystem;

std::optional<std::string> read_disk_file(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  constexpr std::size_t kMax = 1 << 20;
  std::string text(kMax + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  const auto got = static_cast<std::size_t>(in.gcount());
  if (got > kMax) return std::nullopt;
  text.resize(got);
  return text;
}

bool is_name(const std::string& s) {
  if (s.empty() || s.size() > 128) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-'))
      return false;
  return true;
}

bool is_snake(const std::string& s) {
  if (s.empty() || !(s[0] >= 'a' && s[0] <= 'z')) return false;
  for (char c : s)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  return true;
}

std::string quote(const std::string& s) {
  std::string q = s.size() > 40 ? s.substr(0, 40) + "..." : s;
  for (char& c : q)
    if (static_cast<unsigned char>(c) < 0x20) c = ' ';
  return fmt::format("'{}'", q);
}

// What a YAML node is, for "got ..." in messages (a scalar: quoted).
std::string describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsScalar()) return quote(n.Scalar());
  if (n.IsSequence()) return "a list";
  return "a mapping";
}

// A scalar's text; "" for any other node (a mapping key that is a list, say).
std::string scalar_text(const YAML::Node& n) { return n.IsScalar() ? n.Scalar() : ""; }

// "an int", "a double".
std::string a_(std::string_view type) {
  const bool vowel =
      !type.empty() && std::string_view("aeiou").find(type[0]) != std::string_view::npos;
  return fmt::format("{} {}", vowel ? "an" : "a", type);
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += fmt::format("{}{}", i ? ", " : "", v[i]);
  return s;
}

std::string suggest(const std::string& word, const std::vector<std::string>& candidates) {
  const std::string m = did_you_mean(word, candidates);
  return m.empty() ? "" : fmt::format("; did you mean '{}'?", m);
}

// The text of a parameter as written, for tree views.
std::string written(const YAML::Node& n) {
  if (n.IsScalar()) return n.Tag() == "!" ? fmt::format("\"{}\"", n.Scalar()) : n.Scalar();
  if (n.IsSequence()) {
    std::vector<std::string> items;
    for (const auto& e : n) items.push_back(e.IsScalar() ? written(e) : "...");
    return fmt::format("[{}]", join(items));
  }
  return "{...}";
}

YAML::Node undefined() { return YAML::Node(YAML::NodeType::Undefined); }

struct Scope {
  std::string file;  // as shown in diagnostics
  fs::path dir;
  Blackboard* bb = nullptr;
  std::map<std::string, const ValueType*> known;  // provided names: blackboard, remaps
  std::map<std::string, const ValueType*> written;
  std::set<std::string>
      remapped;  // set by the including subtree: they win over blackboard: defaults
  struct Read {
    std::string name;
    const ValueType* want;
    YAML::Mark mark;
    std::string what;  // "'duration_s' of 'wait'"
  };
  std::vector<Read> reads;
};

class Loader {
 public:
  Loader(const Registry& r, const LoadOptions& o)
      : registry_(r), options_(o), custom_reader_(static_cast<bool>(o.read_file)) {
    if (!options_.read_file) options_.read_file = read_disk_file;
  }

  LoadResult load(const std::string& text, const std::string& file, const std::string& key) {
    LoadResult result;
    include_stack_.push_back(key);
    include_display_.push_back(file);
    YAML::Node doc;
    Scope scope;
    scope.file = file;
    scope.dir = fs::path(file).parent_path();
    if (parse(text, scope, doc)) {
      auto tree = std::make_unique<Tree>("");
      tree_ = tree.get();
      scope.bb = &tree->blackboard();
      std::string mission;
      std::unique_ptr<Node> root = load_file(doc, scope, "", 0, &mission, tree.get());
      if (root) check_named_codes();
      if (root && diagnostics_.empty()) {
        tree->set_mission(mission);
        tree->set_root(std::move(root));
        result.tree = std::move(tree);
      }
    }
    result.diagnostics = std::move(diagnostics_);
    if (!result.diagnostics.empty()) result.tree.reset();
    return result;
  }

 private:
  void error(const Scope& s, const YAML::Mark& m, std::string message) {
    Diagnostic d;
    d.file = s.file;
    if (!m.is_null()) {
      d.line = m.line + 1;
      d.column = m.column + 1;
    }
    d.message = std::move(message);
    if (diagnostics_.size() < 1000) diagnostics_.push_back(std::move(d));
  }

  static YAML::Mark mark(const YAML::Node& n, const YAML::Mark& fallback) {
    if (!n.IsDefined()) return fallback;
    YAML::Mark m = n.Mark();
    return m.is_null() ? fallback : m;
  }

  bool parse(const std::string& text, const Scope& s, YAML::Node& doc) {
    try {
      doc = YAML::Load(text);
      return true;
    } catch (const YAML::Exception& e) {
      error(s, e.mark, fmt::format("malformed YAML: {} (expected valid YAML)", e.msg));
    } catch (const std::exception& e) {
      error(s, YAML::Mark(), fmt::format("malformed YAML: {} (expected valid YAML)", e.what()));
    }
    return false;
  }

  // A mission document: checks the top-level keys, fills the scope's
  // blackboard and builds the tree under `path_prefix`.
  std::unique_ptr<Node> load_file(const YAML::Node& doc, Scope& s, const std::string& path_prefix,
                                  int depth, std::string* mission, Tree* tree) {
    const YAML::Mark top{};
    if (!doc.IsMap()) {
      error(s, mark(doc, top),
            fmt::format("a mission file is a mapping, got {} (expected keys mission: and tree:)",
                        describe(doc)));
      return nullptr;
    }
    static const std::vector<std::string> kKeys = {"mission", "description",   "blackboard",
                                                   "tree",    "tick_period_s", "max_time_s",
                                                   "safety",  "calibration"};
    YAML::Node tree_yaml = undefined(), blackboard = undefined();
    bool have_mission = false;
    std::set<std::string> seen;
    for (auto it = doc.begin(); it != doc.end(); ++it) {
      const YAML::Node k = it->first, v = it->second;
      const std::string key = scalar_text(k);
      const YAML::Mark km = mark(k, mark(doc, top));
      if (!seen.insert(key).second) {
        error(s, km, fmt::format("duplicate key {} (expected each key once)", quote(key)));
        continue;
      }
      if (key == "mission") {
        have_mission = true;
        if (!v.IsScalar() || v.Scalar().empty())
          error(s, mark(v, km),
                fmt::format("mission: must be a name, got {} (expected a string)", describe(v)));
        else if (mission)
          *mission = v.Scalar();
      } else if (key == "description") {
        if (!v.IsScalar())
          error(s, mark(v, km),
                fmt::format("description: must be text, got {} (expected a string)", describe(v)));
      } else if (key == "blackboard") {
        blackboard = v;
      } else if (key == "tree") {
        tree_yaml = v;
      } else if (key == "safety") {
        load_safety(v, km, s, tree);
      } else if (key == "calibration") {
        load_calibration(v, km, s, depth, tree);
      } else if (key == "tick_period_s" || key == "max_time_s") {
        double d = 0;
        if (!ValueTraits<double>::parse(v, d) || d <= 0) {
          error(s, mark(v, km),
                fmt::format("{}: has a bad value {} (expected a number > 0)", key, describe(v)));
        } else if (tree) {
          (key == "tick_period_s" ? tree->tick_period_s : tree->max_time_s) = d;
        }
      } else {
        error(s, km,
              fmt::format("unknown key {} in a mission file (expected one of: {}{})", quote(key),
                          join(kKeys), suggest(key, kKeys)));
      }
    }
    if (!have_mission) error(s, mark(doc, top), "missing key 'mission' (expected mission: NAME)");
    if (blackboard.IsDefined() && !blackboard.IsNull()) load_blackboard(blackboard, s);
    if (!tree_yaml.IsDefined()) {
      error(s, mark(doc, top), "missing key 'tree' (expected tree: with the root node)");
      return nullptr;
    }
    auto root = build(tree_yaml, s, path_prefix, "", depth, mark(doc, top));
    check_reads(s);
    return root;
  }

  // calibration: FILE, relative to the mission file: it must be readable
  // (what is in it the run checks); only in the top-level mission file.
  void load_calibration(const YAML::Node& v, const YAML::Mark& km, Scope& s, int depth,
                        Tree* tree) {
    if (!v.IsScalar() || v.Scalar().empty()) {
      error(s, mark(v, km),
            fmt::format("calibration: must be a file name, got {} (expected the calibration.yaml "
                        "of `dock6d calibrate chain`, relative to this file)",
                        describe(v)));
      return;
    }
    if (depth > 0) {
      error(s, km,
            "calibration: in a subtree file (expected it in the top-level mission file only)");
      return;
    }
    const fs::path file(v.Scalar());
    const std::string resolved =
        (file.is_absolute() ? file : s.dir / file).lexically_normal().string();
    if (!options_.read_file(resolved)) {
      error(s, mark(v, km),
            fmt::format("cannot read calibration file '{}' (expected a calibration.yaml, "
                        "relative to {})",
                        resolved, s.file));
      return;
    }
    if (tree) tree->calibration_file = resolved;
  }

  // safety: {limit: number, ...}: the robot's safety limits this mission
  // sets (Registry::safety_limits() names them; none declared: any name).
  void load_safety(const YAML::Node& v, const YAML::Mark& km, Scope& s, Tree* tree) {
    if (!v.IsMap()) {
      error(s, mark(v, km),
            fmt::format("safety: must be a mapping, got {} (expected limit: number pairs)",
                        describe(v)));
      return;
    }
    std::vector<std::string> names;
    for (const auto& l : registry_.safety_limits()) names.push_back(l.name);
    for (auto it = v.begin(); it != v.end(); ++it) {
      const std::string name = scalar_text(it->first);
      const YAML::Mark nm = mark(it->first, v.Mark());
      if (!names.empty() && std::find(names.begin(), names.end(), name) == names.end()) {
        error(s, nm,
              fmt::format("unknown safety limit {} (expected one of: {}{})", quote(name),
                          join(names), suggest(name, names)));
        continue;
      }
      double d = 0;
      if (!ValueTraits<double>::parse(it->second, d) || d < 0) {
        error(s, mark(it->second, nm),
              fmt::format("safety limit '{}' has a bad value {} (expected a number >= 0)", name,
                          describe(it->second)));
        continue;
      }
      if (tree) tree->safety_limits[name] = d;
    }
  }

  void load_blackboard(const YAML::Node& bb, Scope& s) {
    if (!bb.IsMap()) {
      error(s, bb.Mark(),
            fmt::format("blackboard: must be a mapping, got {} (expected name: value pairs)",
                        describe(bb)));
      return;
    }
    for (auto it = bb.begin(); it != bb.end(); ++it) {
      const YAML::Node k = it->first, v = it->second;
      const std::string key = scalar_text(k);
      if (!is_name(key)) {
        error(s, mark(k, bb.Mark()),
              fmt::format("blackboard name {} is not a name (expected letters, digits, _ . -)",
                          describe(k)));
        continue;
      }
      std::string expected;
      Value value = infer_value(v, &expected);
      if (value.empty()) {
        error(s, mark(v, mark(k, bb.Mark())),
              fmt::format("blackboard entry '{}' has an unsupported value {} (expected {})", key,
                          describe(v), expected));
        continue;
      }
      if (s.remapped.contains(key)) continue;
      if (s.known.contains(key)) {
        error(s, mark(k, bb.Mark()),
              fmt::format("duplicate blackboard entry '{}' (expected each name once)", key));
        continue;
      }
      s.known[key] = value.type;
      s.bb->set_value(key, std::move(value));
    }
  }

  void check_reads(Scope& s) {
    std::vector<std::string> names;
    for (const auto& [n, t] : s.known) names.push_back(n);
    for (const auto& [n, t] : s.written) names.push_back(n);
    for (const auto& r : s.reads) {
      if (r.name == kFailureCodeKey || r.name == kFailureMessageKey || r.name == kFailureNodeKey) {
        if (r.want != &value_type<std::string>() && r.want != &value_type<Value>())
          error(
              s, r.mark,
              fmt::format("reference '{{{}}}' is a string entry, but {} is {} (expected {} entry)",
                          r.name, r.what, r.want->name, a_(r.want->name)));
        continue;
      }
      const ValueType* have = nullptr;
      if (auto it = s.known.find(r.name); it != s.known.end())
        have = it->second;
      else if (auto w = s.written.find(r.name); w != s.written.end())
        have = w->second;
      else {
        error(s, r.mark,
              fmt::format(
                  "unresolvable reference '{{{}}}' for {} (expected a name under blackboard:, "
                  "a subtree remap, or an output of a node in this file{})",
                  r.name, r.what, suggest(r.name, names)));
        continue;
      }
      const ValueType* any = &value_type<Value>();
      if (have == any || r.want == any || have == r.want) continue;
      if (r.want == &value_type<double>() && have == &value_type<int>()) continue;
      error(s, r.mark,
            fmt::format("reference '{{{}}}' is {} entry, but {} is {} (expected {} entry)", r.name,
                        a_(have->name), r.what, r.want->name, a_(r.want->name)));
    }
  }

  // Checks one parameter and records it in `args`. Returns false on a problem.
  bool load_param(const ParamSpec& spec, const YAML::Node& v, const YAML::Mark& m,
                  const NodeType& type, Scope& s, NodeArgs& args) {
    const std::string what = fmt::format("'{}' of '{}'", spec.name, type.name());
    ParamValue pv;
    pv.spec = &spec;
    if (spec.output) {
      std::string name = v.IsScalar() ? reference_name(v.Scalar()) : "";
      if (name.empty() && v.IsScalar() && is_name(v.Scalar())) name = v.Scalar();
      if (name.empty()) {
        error(s, m,
              fmt::format("output {} must name a blackboard entry, got {} (expected a name like "
                          "target or \"{{target}}\")",
                          what, describe(v)));
        return false;
      }
      const ValueType* any = &value_type<Value>();
      const ValueType* have = nullptr;
      if (auto it = s.known.find(name); it != s.known.end())
        have = it->second;
      else if (auto w = s.written.find(name); w != s.written.end())
        have = w->second;
      if (have && have != any && spec.type != any && have != spec.type) {
        error(s, m,
              fmt::format("output {} writes {} to '{}', which holds {} (expected {} entry)", what,
                          spec.type->name, name, have->name, a_(spec.type->name)));
        return false;
      }
      if (!have || have == any) s.written[name] = spec.type;
      pv.reference = name;
      args.params[spec.name] = std::move(pv);
      return true;
    }
    if (v.IsScalar()) {
      std::string ref = reference_name(v.Scalar());
      if (!ref.empty()) {
        s.reads.push_back({ref, spec.type, m, what});
        pv.reference = ref;
        args.params[spec.name] = std::move(pv);
        return true;
      }
    }
    if (v.IsMap() && v.size() == 1 && v.begin()->second.IsNull() && v.begin()->first.IsScalar()) {
      error(s, m,
            fmt::format("parameter {} looks like an unquoted reference (expected \"{{{}}}\" in "
                        "quotes)",
                        what, v.begin()->first.Scalar()));
      return false;
    }
    if (spec.reference_only) {
      error(s, m,
            fmt::format("parameter {} must be a reference, got {} (expected \"{{name}}\")", what,
                        describe(v)));
      return false;
    }
    if (spec.type == &value_type<Value>()) {
      std::string expected;
      pv.literal = infer_value(v, &expected);
      if (pv.literal.empty()) {
        error(s, m,
              fmt::format("parameter {} has the wrong type, got {} (expected {})", what,
                          describe(v), expected));
        return false;
      }
    } else if (!spec.type->parse) {
      error(s, m,
            fmt::format("parameter {} has type {}, which cannot be written literally "
                        "(expected a \"{{reference}}\")",
                        what, spec.type->name));
      return false;
    } else if (!spec.type->parse(v, pv.literal.data)) {
      error(s, m,
            fmt::format("parameter {} has the wrong type, got {} (expected {})", what, describe(v),
                        spec.type->name));
      return false;
    } else {
      pv.literal.type = spec.type;
    }
    for (const auto& c : spec.checks) {
      if (!c.ok(pv.literal)) {
        error(s, m,
              fmt::format("parameter {} has a bad value '{}' (expected {})", what,
                          pv.literal.format(), c.text));
        return false;
      }
    }
    args.params[spec.name] = std::move(pv);
    return true;
  }

  // The parts of a node's body: its parameters and the structural keys of its shape.
  struct Body {
    std::vector<std::pair<YAML::Node, YAML::Node>> params;
    YAML::Node children = undefined(), child = undefined(), on = undefined(), states = undefined(),
               remap = undefined();
    YAML::Mark mark;
    bool ok = true;  // false after a duplicate key: not built, but still checked
  };

  // Builds the node `y` (a mapping with one key, the type). Returns null on problems.
  std::unique_ptr<Node> build(const YAML::Node& y, Scope& s, const std::string& parent_path,
                              const std::string& suffix, int depth, const YAML::Mark& fallback) {
    const YAML::Mark m = mark(y, fallback);
    if (!within_limits(s, m, depth)) return nullptr;
    YAML::Mark km;
    YAML::Node body;
    const NodeType* type = node_type(y, s, m, km, body);
    if (!type) return nullptr;
    NodeArgs args;
    args.type = type->name();
    args.context = &tree_->context();
    args.blackboard = s.bb;
    Body parts;
    if (!split_body(*type, body, s, km, parts)) return nullptr;
    std::string label = type->name();
    std::string summary;
    bool ok = load_params(*type, parts, s, args, label, summary) && parts.ok;
    ok = fill_defaults(*type, parts, s, km, args) && ok;
    note_returned_code(*type, args);
    args.label = label + suffix;
    args.path = parent_path + "/" + args.label;
    ok = load_children(*type, parts, s, args, depth, km) && ok;
    if (!ok) return nullptr;
    return make_node(*type, args, std::move(summary), s, km);
  }

  // Counts the node; false (reported once) past max_depth or max_nodes.
  bool within_limits(Scope& s, const YAML::Mark& m, int depth) {
    if (depth >= options_.max_depth) {
      if (!too_deep_reported_)
        error(s, m,
              fmt::format("nesting too deep (expected at most {} levels of nodes)",
                          options_.max_depth));
      too_deep_reported_ = true;
      return false;
    }
    if (++nodes_ > options_.max_nodes) {
      if (nodes_ == options_.max_nodes + 1)
        error(s, m, fmt::format("too many nodes (expected at most {})", options_.max_nodes));
      return false;
    }
    return true;
  }

  // The registered type of a one-key mapping; sets the key's mark and the body.
  const NodeType* node_type(const YAML::Node& y, Scope& s, const YAML::Mark& m, YAML::Mark& km,
                            YAML::Node& body) {
    if (!y.IsMap() || y.size() != 1) {
      if (y.IsMap() && y.size() > 1) {
        std::vector<std::string> keys;
        for (auto it = y.begin(); it != y.end(); ++it) keys.push_back(quote(it->first.Scalar()));
        error(s, m,
              fmt::format("a node has one key, its type, but this mapping has {}: {} (expected "
                          "one node per list item)",
                          y.size(), join(keys)));
      } else {
        error(s, m,
              fmt::format("a node must be a mapping with one key, the node type, got {} "
                          "(expected e.g. wait: {{duration_s: 1}})",
                          describe(y)));
      }
      return nullptr;
    }
    const auto kv = y.begin();
    const YAML::Node key = kv->first;
    body = kv->second;
    const std::string type_name = scalar_text(key);
    km = mark(key, m);
    const NodeType* type = registry_.find(type_name);
    if (!type) {
      error(s, km,
            fmt::format("unknown node type {} (expected a registered node type{})", describe(key),
                        suggest(type_name, registry_.names()).empty()
                            ? ", see dock6d nodes"
                            : suggest(type_name, registry_.names())));
    }
    return type;
  }

  // Splits the body into parameters and the structural keys of the type's
  // shape. False if the body cannot be a node's body at all; a duplicate
  // key clears parts.ok.
  bool split_body(const NodeType& type, const YAML::Node& body, Scope& s, const YAML::Mark& km,
                  Body& parts) {
    const Shape shape = type.child_shape();
    parts.mark = mark(body, km);
    if (shape == Shape::kChildren && body.IsSequence()) {
      parts.children = body;
    } else if (body.IsMap()) {
      std::set<std::string> seen;
      for (auto it = body.begin(); it != body.end(); ++it) {
        const std::string k = scalar_text(it->first);
        if (!seen.insert(k).second) {
          error(s, mark(it->first, parts.mark),
                fmt::format("duplicate parameter {} for '{}' (expected each "
                            "parameter once)",
                            quote(k), type.name()));
          parts.ok = false;
          continue;
        }
        if (shape == Shape::kChildren && k == "children")
          parts.children = it->second;
        else if ((shape == Shape::kChild || shape == Shape::kRecover) && k == "child")
          parts.child = it->second;
        else if (shape == Shape::kRecover && k == "on")
          parts.on = it->second;
        else if (shape == Shape::kStates && k == "states")
          parts.states = it->second;
        else if (shape == Shape::kSubtree && k == "remap")
          parts.remap = it->second;
        else
          parts.params.emplace_back(it->first, it->second);
      }
    } else if (!body.IsNull()) {
      error(s, parts.mark,
            fmt::format("the body of '{}' must be {}, got {} (expected {})", type.name(),
                        shape == Shape::kChildren ? "a list of children or a mapping" : "a mapping",
                        describe(body), expected_body(type)));
      return false;
    }
    return true;
  }

  // The reserved keys (`name`, the conditions) and the declared parameters, as written.
  bool load_params(const NodeType& type, const Body& parts, Scope& s, NodeArgs& args,
                   std::string& label, std::string& summary) {
    bool ok = true;
    std::vector<std::string> declared = {"name"};
    for (const auto& p : type.params()) declared.push_back(p.name);
    for (const char* k : structural_keys(type.child_shape())) declared.push_back(k);
    for (const auto& [k, v] : parts.params) {
      const std::string pname = scalar_text(k);
      const YAML::Mark pm = mark(k, parts.mark);
      if (pname == "name") {
        if (!v.IsScalar() || !is_name(v.Scalar())) {
          error(s, mark(v, pm),
                fmt::format("name of '{}' must be a name, got {} (expected letters, "
                            "digits, _ . -)",
                            type.name(), describe(v)));
          ok = false;
        } else {
          label = v.Scalar();
        }
        continue;
      }
      if (is_condition_key(pname)) {
        if (!load_condition(pname, v, mark(v, pm), type, s, args)) ok = false;
        summary += fmt::format("{}{}={}", summary.empty() ? "" : " ", pname, written(v));
        continue;
      }
      const ParamSpec* spec = type.param(pname);
      if (!spec) {
        error(s, pm,
              fmt::format(
                  "unknown parameter {} for '{}' (expected {}{})", describe(k), type.name(),
                  declared.size() > 1 ? fmt::format("one of: {}", join(declared)) : "only name",
                  suggest(pname, declared)));
        ok = false;
        continue;
      }
      if (!load_param(*spec, v, mark(v, pm), type, s, args)) ok = false;
      summary += fmt::format("{}{}={}", summary.empty() ? "" : " ", pname, written(v));
    }
    return ok;
  }

  // Defaults for the declared parameters not written; false if a required one is missing.
  bool fill_defaults(const NodeType& type, const Body& parts, Scope& s, const YAML::Mark& km,
                     NodeArgs& args) {
    bool ok = true;
    for (const auto& spec : type.params()) {
      if (args.params.contains(spec.name)) continue;
      bool given = false;
      for (const auto& [k, v] : parts.params)
        given = given || (k.IsScalar() && k.Scalar() == spec.name);
      if (given) continue;  // given but wrong: already reported
      if (spec.default_value) {
        ParamValue pv;
        pv.spec = &spec;
        pv.literal = *spec.default_value;
        args.params[spec.name] = std::move(pv);
      } else if (spec.required) {
        error(s, km,
              fmt::format("missing parameter '{}' for '{}' (expected {}: {}, {})", spec.name,
                          type.name(), spec.name, spec.type->name, spec.meaning));
        ok = false;
      }
    }
    return ok;
  }

  // The children, by the type's shape.
  bool load_children(const NodeType& type, const Body& parts, Scope& s, NodeArgs& args, int depth,
                     const YAML::Mark& km) {
    switch (type.child_shape()) {
      case Shape::kLeaf:
        return true;
      case Shape::kChildren:
        return load_child_list(type, parts, s, args, depth, km);
      case Shape::kChild:
      case Shape::kRecover: {
        bool ok = true;
        if (!parts.child.IsDefined()) {
          error(s, km, fmt::format("'{}' needs a child (expected child: NODE)", type.name()));
          ok = false;
        } else {
          auto c = build(parts.child, s, args.path, "", depth + 1, km);
          if (!c) ok = false;
          args.children.push_back(std::move(c));
          args.child_names.push_back("");
        }
        if (type.child_shape() == Shape::kRecover)
          ok = load_recoveries(parts.on, s, args, depth, km) && ok;
        return ok;
      }
      case Shape::kStates:
        return load_states(parts.states, s, args, depth, km);
      case Shape::kSubtree:
        return load_subtree(parts.remap, s, args, depth, km);
    }
    return true;
  }

  bool load_child_list(const NodeType& type, const Body& parts, Scope& s, NodeArgs& args, int depth,
                       const YAML::Mark& km) {
    const YAML::Node& children = parts.children;
    if (children.IsDefined() && !children.IsNull() && !children.IsSequence()) {
      error(s, mark(children, parts.mark),
            fmt::format("children of '{}' must be a list, got {} (expected "
                        "- NODE items)",
                        type.name(), describe(children)));
      return false;
    }
    bool ok = true;
    const int n = children.IsSequence() ? static_cast<int>(children.size()) : 0;
    if (n < type.min_children()) {
      error(s, km,
            fmt::format("'{}' needs at least {} {}, got {} (expected a list of nodes)", type.name(),
                        type.min_children(), type.min_children() == 1 ? "child" : "children", n));
      ok = false;
    } else if (n > type.max_children()) {
      error(s, km,
            fmt::format("'{}' takes at most {} {}, got {} (expected fewer nodes)", type.name(),
                        type.max_children(), type.max_children() == 1 ? "child" : "children", n));
      ok = false;
    }
    for (int i = 0; i < n; ++i) {
      auto c = build(children[i], s, args.path, fmt::format("[{}]", i), depth + 1, km);
      if (!c) ok = false;
      args.children.push_back(std::move(c));
    }
    return ok;
  }

  // Calls the type's factory; a BuildError becomes a diagnostic at the node.
  std::unique_ptr<Node> make_node(const NodeType& type, NodeArgs& args, std::string summary,
                                  Scope& s, const YAML::Mark& km) {
    try {
      std::unique_ptr<Node> node = type.get_factory()(args);
      if (!node) {
        error(s, km,
              fmt::format("the factory of '{}' built nothing (expected a node)", type.name()));
        return nullptr;
      }
      node->set_summary(std::move(summary));
      return node;
    } catch (const BuildError& e) {
      error(s, km, e.what());
    } catch (const std::exception& e) {
      error(s, km,
            fmt::format("cannot build '{}': {} (expected parameters it accepts)", type.name(),
                        e.what()));
    }
    return nullptr;
  }

  // The pre- and post-condition keys every node takes (NodeConditions).
  static constexpr const char* kConditionKeys[] = {"success_if", "failure_if", "on_success",
                                                   "on_failure"};
  static bool is_condition_key(const std::string& k) {
    for (const char* c : kConditionKeys)
      if (k == c) return true;
    return false;
  }

  // A pre- or post-condition key of any node (NodeConditions).
  bool load_condition(const std::string& key, const YAML::Node& v, const YAML::Mark& m,
                      const NodeType& type, Scope& s, NodeArgs& args) {
    const std::string what = fmt::format("'{}' of '{}'", key, type.name());
    if (key == "success_if") return load_guard(what, v, m, s, args.conditions.success_if);
    if (key == "failure_if") return load_guard(what, v, m, s, args.conditions.failure_if);
    return load_writes(
        what, v, m, s,
        key == "on_success" ? args.conditions.on_success : args.conditions.on_failure);
  }

  // success_if / failure_if: a reference to a bool entry, checked with the file's reads.
  bool load_guard(const std::string& what, const YAML::Node& v, const YAML::Mark& m, Scope& s,
                  std::string& key) {
    const std::string ref = v.IsScalar() ? reference_name(v.Scalar()) : "";
    if (ref.empty()) {
      error(s, m,
            fmt::format("{} must be a reference to a bool entry, got {} (expected \"{{name}}\")",
                        what, describe(v)));
      return false;
    }
    s.reads.push_back({ref, &value_type<bool>(), m, what});
    key = ref;
    return true;
  }

  // on_success / on_failure: name: literal pairs, each written like an output.
  bool load_writes(const std::string& what, const YAML::Node& v, const YAML::Mark& m, Scope& s,
                   std::vector<std::pair<std::string, Value>>& writes) {
    if (!v.IsMap() || v.size() == 0) {
      error(s, m,
            fmt::format("{} must be a mapping, got {} (expected name: value pairs to write)", what,
                        describe(v)));
      return false;
    }
    bool ok = true;
    for (auto it = v.begin(); it != v.end(); ++it) {
      const std::string name = scalar_text(it->first);
      const YAML::Mark em = mark(it->first, m);
      if (!is_name(name)) {
        error(s, em,
              fmt::format("{} names {}, not a blackboard name (expected letters, digits, _ . -)",
                          what, describe(it->first)));
        ok = false;
        continue;
      }
      std::string expected;
      Value value = infer_value(it->second, &expected);
      if (value.empty()) {
        error(s, mark(it->second, em),
              fmt::format("{} writes an unsupported value {} to '{}' (expected {})", what,
                          describe(it->second), name, expected));
        ok = false;
        continue;
      }
      const ValueType* have = nullptr;
      if (auto k = s.known.find(name); k != s.known.end())
        have = k->second;
      else if (auto w = s.written.find(name); w != s.written.end())
        have = w->second;
      if (have && have != &value_type<Value>() && have != value.type) {
        error(s, mark(it->second, em),
              fmt::format("{} writes {} to '{}', which holds {} (expected {} value)", what,
                          value.type->name, name, have->name, a_(have->name)));
        ok = false;
        continue;
      }
      if (!have || have == &value_type<Value>()) s.written[name] = value.type;
      writes.emplace_back(name, std::move(value));
    }
    return ok;
  }

  static std::vector<const char*> structural_keys(Shape shape) {
    switch (shape) {
      case Shape::kChildren:
        return {"children"};
      case Shape::kChild:
        return {"child"};
      case Shape::kRecover:
        return {"child", "on"};
      case Shape::kStates:
        return {"states"};
      case Shape::kSubtree:
        return {"remap"};
      default:
        return {};
    }
  }

  static std::string expected_body(const NodeType& t) {
    switch (t.child_shape()) {
      case Shape::kLeaf:
        return t.name() + ": {param: value, ...}";
      case Shape::kChildren:
        return t.name() + ": [NODE, ...]";
      case Shape::kChild:
        return t.name() + ": {child: NODE, ...}";
      case Shape::kRecover:
        return "recover: {child: NODE, on: {code: NODE}}";
      case Shape::kStates:
        return "state_machine: {initial: NAME, states: {...}}";
      case Shape::kSubtree:
        return "subtree: {file: FILE, remap: {...}}";
    }
    return "";
  }

  bool load_recoveries(const YAML::Node& on, Scope& s, NodeArgs& args, int depth,
                       const YAML::Mark& km) {
    if (!on.IsDefined() || on.IsNull()) {
      error(s, km, "'recover' needs recoveries (expected on: {failure_code: NODE, ...})");
      return false;
    }
    if (!on.IsMap()) {
      error(s, on.Mark(),
            fmt::format("on: of 'recover' must be a mapping, got {} (expected "
                        "failure_code: NODE pairs)",
                        describe(on)));
      return false;
    }
    bool ok = true;
    std::set<std::string> seen;
    for (auto it = on.begin(); it != on.end(); ++it) {
      const std::string code = scalar_text(it->first);
      const YAML::Mark cm = mark(it->first, on.Mark());
      if (!is_snake(code)) {
        error(s, cm,
              fmt::format("recovery key {} is not a failure code (expected a snake_case code "
                          "like target_lost, or failure for any)",
                          describe(it->first)));
        ok = false;
        continue;
      }
      if (!seen.insert(code).second) {
        error(s, cm, fmt::format("duplicate recovery for '{}' (expected each code once)", code));
        ok = false;
        continue;
      }
      if (code != "failure") named_codes_.push_back({s.file, cm, code, "recovery"});
      auto c = build(it->second, s, args.path, fmt::format("[{}]", code), depth + 1, cm);
      if (!c) ok = false;
      args.children.push_back(std::move(c));
      args.child_names.push_back(code);
    }
    return ok;
  }

  bool load_states(const YAML::Node& states, Scope& s, NodeArgs& args, int depth,
                   const YAML::Mark& km) {
    if (!states.IsMap() || states.size() == 0) {
      error(s, mark(states, km),
            fmt::format("'state_machine' needs states, got {} (expected "
                        "states: {{NAME: {{tree: NODE, on: {{...}}}}}})",
                        describe(states)));
      return false;
    }
    bool ok = true;
    std::vector<std::string> names;
    std::vector<std::pair<YAML::Node, YAML::Mark>> targets;  // to check once all names are known
    for (auto it = states.begin(); it != states.end(); ++it) {
      const std::string name = scalar_text(it->first);
      const YAML::Mark sm = mark(it->first, states.Mark());
      if (!is_name(name) || name == "SUCCESS" || name == "FAILURE") {
        error(s, sm,
              fmt::format("state name {} is not allowed (expected a name other than SUCCESS "
                          "and FAILURE)",
                          describe(it->first)));
        ok = false;
        continue;
      }
      if (std::find(names.begin(), names.end(), name) != names.end()) {
        error(s, sm, fmt::format("duplicate state '{}' (expected each state once)", name));
        ok = false;
        continue;
      }
      const YAML::Node st = it->second;
      if (!st.IsMap()) {
        error(s, mark(st, sm),
              fmt::format("state '{}' must be a mapping, got {} (expected tree: NODE "
                          "and on: {{...}})",
                          name, describe(st)));
        ok = false;
        continue;
      }
      YAML::Node tree = undefined(), on = undefined();
      for (auto f = st.begin(); f != st.end(); ++f) {
        const std::string k = scalar_text(f->first);
        if (k == "tree")
          tree = f->second;
        else if (k == "on")
          on = f->second;
        else {
          error(s, mark(f->first, sm),
                fmt::format("unknown key {} in state '{}' (expected tree or on{})", quote(k), name,
                            suggest(k, {"tree", "on"})));
          ok = false;
        }
      }
      names.push_back(name);
      std::map<std::string, std::string> transitions;
      if (on.IsDefined() && !on.IsNull()) {
        if (!on.IsMap()) {
          error(s, on.Mark(),
                fmt::format("on: of state '{}' must be a mapping, got {} (expected "
                            "outcome: STATE pairs)",
                            name, describe(on)));
          ok = false;
        } else {
          for (auto t = on.begin(); t != on.end(); ++t) {
            const std::string outcome = scalar_text(t->first);
            if (!is_snake(outcome)) {
              error(
                  s, mark(t->first, on.Mark()),
                  fmt::format("outcome {} of state '{}' is not success, failure or a failure code "
                              "(expected a snake_case code)",
                              quote(outcome), name));
              ok = false;
              continue;
            }
            if (!t->second.IsScalar()) {
              error(s, mark(t->second, on.Mark()),
                    fmt::format(
                        "transition on '{}' of state '{}' must name a state, got {} (expected "
                        "a state name, SUCCESS or FAILURE)",
                        outcome, name, describe(t->second)));
              ok = false;
              continue;
            }
            if (outcome != "success" && outcome != "failure")
              named_codes_.push_back(
                  {s.file, mark(t->first, on.Mark()), outcome, "outcome of state '" + name + "'"});
            transitions[outcome] = t->second.Scalar();
            targets.emplace_back(t->second, mark(t->second, on.Mark()));
          }
        }
      }
      if (!tree.IsDefined()) {
        error(s, sm, fmt::format("state '{}' needs a tree (expected tree: NODE)", name));
        ok = false;
        args.children.push_back(nullptr);
      } else {
        auto c = build(tree, s, args.path, fmt::format("[{}]", name), depth + 1, sm);
        if (!c) ok = false;
        args.children.push_back(std::move(c));
      }
      args.child_names.push_back(name);
      args.transitions.push_back(std::move(transitions));
    }
    for (const auto& [t, tm] : targets) {
      const std::string target = t.Scalar();
      if (target == "SUCCESS" || target == "FAILURE") continue;
      if (std::find(names.begin(), names.end(), target) == names.end()) {
        std::vector<std::string> all = names;
        all.push_back("SUCCESS");
        all.push_back("FAILURE");
        error(s, tm,
              fmt::format("transition to unknown state {} (expected one of: {}{})", quote(target),
                          join(all), suggest(target, all)));
        ok = false;
      }
    }
    if (auto it = args.params.find("initial");
        it != args.params.end() && !it->second.is_reference()) {
      const std::string initial = *it->second.literal.get_if<std::string>();
      if (std::find(names.begin(), names.end(), initial) == names.end() && !names.empty()) {
        error(s, km,
              fmt::format("initial state {} is not a state (expected one of: {}{})", quote(initial),
                          join(names), suggest(initial, names)));
        ok = false;
      }
    }
    return ok;
  }

  bool load_subtree(const YAML::Node& remap, Scope& s, NodeArgs& args, int depth,
                    const YAML::Mark& km) {
    auto fit = args.params.find("file");
    if (fit == args.params.end()) return false;  // missing: reported
    if (fit->second.is_reference()) {
      error(s, km,
            "parameter 'file' of 'subtree' must be a literal (expected a file name, not a "
            "reference)");
      return false;
    }
    const std::string file = *fit->second.literal.get_if<std::string>();
    const fs::path resolved = fs::path(file).is_absolute() ? fs::path(file) : s.dir / file;
    std::string key = resolved.lexically_normal().string();
    if (!custom_reader_) {
      std::error_code ec;
      const fs::path c = fs::weakly_canonical(resolved, ec);
      if (!ec) key = c.string();
    }
    const std::string shown = resolved.lexically_normal().string();
    if (std::find(include_stack_.begin(), include_stack_.end(), key) != include_stack_.end()) {
      std::vector<std::string> chain = include_display_;
      chain.push_back(shown);
      error(s, km,
            fmt::format("subtree include cycle: {} (expected files that do not include themselves)",
                        fmt::join(chain, " -> ")));
      return false;
    }
    const std::optional<std::string> text = options_.read_file(shown);
    if (!text) {
      error(s, km,
            fmt::format("cannot read subtree file '{}' (expected a mission file, relative to {})",
                        shown, s.file));
      return false;
    }
    auto scope_bb = std::make_unique<Blackboard>(s.bb);
    Scope inner;
    inner.file = shown;
    inner.dir = resolved.parent_path();
    inner.bb = scope_bb.get();
    YAML::Node doc;
    if (!parse(*text, inner, doc)) return false;

    bool ok = true;
    // Remaps first: they shadow the included file's own blackboard defaults.
    std::vector<std::pair<std::string, std::string>> ref_remaps;  // inner, outer
    std::vector<YAML::Mark> ref_marks;
    if (remap.IsDefined() && !remap.IsNull()) {
      if (!remap.IsMap()) {
        error(s, remap.Mark(),
              fmt::format("remap: must be a mapping, got {} (expected inner_name: "
                          "\"{{outer_name}}\" or a literal)",
                          describe(remap)));
        ok = false;
      } else {
        for (auto it = remap.begin(); it != remap.end(); ++it) {
          const std::string name = scalar_text(it->first);
          const YAML::Mark rm = mark(it->first, remap.Mark());
          if (!is_name(name)) {
            error(s, rm,
                  fmt::format("remap name {} is not a name (expected letters, digits, _ . -)",
                              describe(it->first)));
            ok = false;
            continue;
          }
          const YAML::Node v = it->second;
          const std::string outer = v.IsScalar() ? reference_name(v.Scalar()) : "";
          if (!outer.empty()) {
            scope_bb->remap(name, *s.bb, outer);
            inner.known[name] = &value_type<Value>();
            inner.remapped.insert(name);
            ref_remaps.emplace_back(name, outer);
            ref_marks.push_back(mark(v, rm));
          } else {
            std::string expected;
            Value value = infer_value(v, &expected);
            if (value.empty()) {
              error(s, mark(v, rm),
                    fmt::format("remap '{}' has an unsupported value {} (expected "
                                "\"{{outer_name}}\" or {})",
                                name, describe(v), expected));
              ok = false;
              continue;
            }
            inner.known[name] = value.type;
            inner.remapped.insert(name);
            scope_bb->set_value(name, std::move(value));
          }
        }
      }
    }
    include_stack_.push_back(key);
    include_display_.push_back(shown);
    auto root = load_file(doc, inner, args.path, depth + 1, nullptr, nullptr);
    include_stack_.pop_back();
    include_display_.pop_back();
    for (std::size_t i = 0; i < ref_remaps.size(); ++i) {
      const auto& [in, out] = ref_remaps[i];
      // Written inside: the outer name gets a value from the subtree. Else it must exist outside.
      if (auto w = inner.written.find(in); w != inner.written.end()) {
        if (!s.known.contains(out) && !s.written.contains(out)) s.written[out] = w->second;
      } else {
        s.reads.push_back(
            {out, &value_type<Value>(), ref_marks[i], fmt::format("remap '{}' of 'subtree'", in)});
      }
    }
    if (!root) return false;
    args.children.push_back(std::move(root));
    args.scope = std::move(scope_bb);
    return ok;
  }

  // The code a `fail`-like node fails with (NodeType::returns_param): a
  // literal is a code this mission may name; a reference could be any.
  void note_returned_code(const NodeType& type, const NodeArgs& args) {
    if (type.code_param().empty()) return;
    const auto it = args.params.find(type.code_param());
    if (it == args.params.end()) return;
    if (it->second.is_reference()) {
      any_mission_code_ = true;
    } else if (const auto* code = it->second.literal.get_if<std::string>()) {
      mission_codes_.insert(*code);
    }
  }

  // Every code named in `on:` must be one some node can return: the
  // registry's list (Registry::failure_codes()) or a literal of a `fail`
  // node in the mission. A misspelt code would name a recovery that never runs.
  void check_named_codes() {
    if (any_mission_code_ || registry_.any_code()) return;
    std::vector<std::string> known = registry_.failure_codes();
    known.insert(known.end(), mission_codes_.begin(), mission_codes_.end());
    for (const NamedCode& n : named_codes_) {
      if (std::find(known.begin(), known.end(), n.code) != known.end()) continue;
      Scope where;
      where.file = n.file;
      const std::string hint = suggest(n.code, known);
      error(where, n.mark,
            fmt::format("unknown failure code '{}' in {} (expected a code a node can return{})",
                        n.code, n.where, hint.empty() ? ", see dock6d nodes" : hint));
    }
  }

  struct NamedCode {
    std::string file;
    YAML::Mark mark;
    std::string code;
    std::string where;  // "recovery", "outcome of state 's'"
  };
  std::vector<NamedCode> named_codes_;
  std::set<std::string> mission_codes_;
  bool any_mission_code_ = false;

  const Registry& registry_;
  LoadOptions options_;
  bool custom_reader_;
  Tree* tree_ = nullptr;
  std::vector<Diagnostic> diagnostics_;
  std::vector<std::string> include_stack_;
  std::vector<std::string> include_display_;
  std::size_t nodes_ = 0;
  bool too_deep_reported_ = false;
};

}  // namespace

LoadResult load_mission_file(const std::string& path, const Registry& registry,
                             const LoadOptions& options) {
  const auto text = options.read_file ? options.read_file(path) : read_disk_file(path);
  if (!text) {
    LoadResult r;
    r.diagnostics.push_back({path, 1, 1, "cannot read file (expected an existing mission file)"});
    return r;
  }
  return load_mission_text(*text, path, registry, options);
}

LoadResult load_mission_text(const std::string& text, const std::string& file,
                             const Registry& registry, const LoadOptions& options) {
  std::string key = fs::path(file).lexically_normal().string();
  if (!options.read_file) {
    std::error_code ec;
    const fs::path c = fs::weakly_canonical(file, ec);
    if (!ec) key = c.string();
  }
  return Loader(registry, options).load(text, file, key);
}

}  // namespace dock6d::exec
