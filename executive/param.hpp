// A parameter a node type declares: name, type, default, required, meaning,
// and the checks its literal values must pass. Declared once per node type
// (registry.hpp: NodeType::input/output); the loader validates missions
// against it, `dock6d nodes` prints it and error messages quote it.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "executive/value.hpp"

namespace dock6d::exec {

struct ParamSpec {
  std::string name;
  const ValueType* type = nullptr;  // value_type<Value>() accepts any type
  std::string meaning;              // one line
  bool required = true;
  // An output names the blackboard entry the node writes: `out: target` or
  // `out: "{target}"`. Outputs are never literals.
  bool output = false;
  // The value must be a "{reference}" (e.g. `check`'s key).
  bool reference_only = false;
  std::optional<Value> default_value;
  // Checks of literal values: each returns "" if fine, else what was expected
  // (">= 0", "one of: eq, ne"). Values read from the blackboard at run time
  // are the node's to check.
  struct Check {
    std::string text;  // for documentation, e.g. ">= 0"
    std::function<bool(const Value&)> ok;
  };
  std::vector<Check> checks;
};

// How a parameter is given in a mission: a literal or a blackboard reference.
struct ParamValue {
  const ParamSpec* spec = nullptr;
  Value literal;          // set if !is_reference()
  std::string reference;  // the name inside "{...}", or an output's entry name
  bool is_reference() const { return !reference.empty(); }
};

// "{name}" -> "name"; anything else -> "".
std::string reference_name(std::string_view text);

}  // namespace dock6d::exec
