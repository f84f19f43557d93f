// Node type declarations and the registry (see registry.hpp).
#include "executive/registry.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <iterator>
#include <set>
#include <stdexcept>

#include "executive/enum_names.hpp"

namespace dock6d::exec {

std::string_view to_string(NodeKind kind) {
  constexpr std::string_view kNames[] = {"action", "condition", "control", "decorator"};
  static_assert(std::size(kNames) == static_cast<std::size_t>(NodeKind::kDecorator) + 1);
  return enum_name(kind, kNames);
}

NodeType::NodeType(std::string name, NodeKind kind, std::string meaning)
    : name_(std::move(name)), kind_(kind), meaning_(std::move(meaning)) {
  if (kind == NodeKind::kControl) children(1);
  if (kind == NodeKind::kDecorator) shape(Shape::kChild);
}

NodeType& NodeType::add_param(std::string name, const ValueType& type, std::string meaning,
                              bool required, bool output, std::optional<Value> def) {
  for (const auto& p : params_)
    if (p.name == name)
      throw std::logic_error("node type '" + name_ + "' declares '" + name + "' twice");
  ParamSpec p;
  p.name = std::move(name);
  p.type = &type;
  p.meaning = std::move(meaning);
  p.required = required;
  p.output = output;
  p.default_value = std::move(def);
  params_.push_back(std::move(p));
  return *this;
}

ParamSpec& NodeType::last() {
  if (params_.empty())
    throw std::logic_error("node type '" + name_ + "': modifier before any parameter");
  return params_.back();
}

NodeType& NodeType::optional() {
  last().required = false;
  return *this;
}
NodeType& NodeType::reference_only() {
  last().reference_only = true;
  return *this;
}

namespace {
std::optional<double> as_number(const Value& v) {
  if (auto* d = v.get_if<double>()) return *d;
  if (auto* i = v.get_if<int>()) return *i;
  return std::nullopt;
}
}  // namespace

NodeType& NodeType::at_least(double lo) {
  return check(">= " + format_double(lo), [lo](const Value& v) {
    auto n = as_number(v);
    return !n || *n >= lo;
  });
}
NodeType& NodeType::greater_than(double lo) {
  return check("> " + format_double(lo), [lo](const Value& v) {
    auto n = as_number(v);
    return !n || *n > lo;
  });
}
NodeType& NodeType::at_most(double hi) {
  return check("<= " + format_double(hi), [hi](const Value& v) {
    auto n = as_number(v);
    return !n || *n <= hi;
  });
}
NodeType& NodeType::one_of(std::vector<std::string> choices) {
  std::string text = "one of: ";
  for (std::size_t i = 0; i < choices.size(); ++i) text += (i ? ", " : "") + choices[i];
  return check(text, [choices](const Value& v) {
    auto* s = v.get_if<std::string>();
    return !s || std::find(choices.begin(), choices.end(), *s) != choices.end();
  });
}
NodeType& NodeType::returns(std::vector<std::string> codes) {
  for (auto& c : codes) codes_.push_back(std::move(c));
  return *this;
}
NodeType& NodeType::returns_param(std::string param) {
  code_param_ = std::move(param);
  return *this;
}
NodeType& NodeType::returns_any_code() {
  any_code_ = true;
  return *this;
}

NodeType& NodeType::snake_case() {
  return check("a snake_case code like target_lost", [](const Value& v) {
    auto* s = v.get_if<std::string>();
    if (!s) return true;
    if (s->empty() || !(s->front() >= 'a' && s->front() <= 'z')) return false;
    for (char c : *s)
      if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
    return true;
  });
}
NodeType& NodeType::check(std::string expected, std::function<bool(const Value&)> ok) {
  last().checks.push_back({std::move(expected), std::move(ok)});
  return *this;
}

NodeType& NodeType::shape(Shape s) {
  shape_ = s;
  if (s != Shape::kChildren) min_children_ = max_children_ = 0;
  return *this;
}
NodeType& NodeType::children(int min, int max) {
  shape_ = Shape::kChildren;
  min_children_ = min;
  max_children_ = max;
  return *this;
}
NodeType& NodeType::factory(Factory f) {
  factory_ = std::move(f);
  return *this;
}

const ParamSpec* NodeType::param(std::string_view name) const {
  for (const auto& p : params_)
    if (p.name == name) return &p;
  return nullptr;
}

void Registry::add(NodeType type) {
  if (!type.get_factory()) throw std::logic_error("node type '" + type.name() + "' has no factory");
  if (types_.contains(type.name()))
    throw std::logic_error("node type '" + type.name() + "' registered twice");
  std::string name = type.name();
  types_.emplace(std::move(name), std::move(type));
}

const NodeType* Registry::find(std::string_view name) const {
  auto it = types_.find(name);
  return it == types_.end() ? nullptr : &it->second;
}

void Registry::replace_factory(std::string_view name, Factory factory) {
  auto it = types_.find(name);
  if (it == types_.end())
    throw std::logic_error("no node type '" + std::string(name) + "' to replace");
  it->second.factory(std::move(factory));
}

std::vector<const NodeType*> Registry::types() const {
  std::vector<const NodeType*> out;
  for (const auto& [n, t] : types_) out.push_back(&t);
  return out;
}

std::vector<std::string> Registry::names() const {
  std::vector<std::string> out;
  for (const auto& [n, t] : types_) out.push_back(n);
  return out;
}

std::vector<std::string> Registry::failure_codes() const {
  std::set<std::string> all;
  for (const auto& g : general_failure_codes()) all.insert(std::string(g.code));
  for (const auto& [n, t] : types_) all.insert(t.codes().begin(), t.codes().end());
  return {all.begin(), all.end()};
}

bool Registry::any_code() const {
  for (const auto& [n, t] : types_)
    if (t.any_code()) return true;
  return false;
}

std::string describe_param(const ParamSpec& p) {
  std::string s = p.output ? fmt::format("output {}", p.type->name) : std::string(p.type->name);
  if (p.default_value) {
    const Value& d = *p.default_value;
    std::string text = d.format();
    if (d.type == &value_type<std::string>()) text = "\"" + text + "\"";
    s += ", default " + text;
  } else if (p.required) {
    s += ", required";
  } else {
    s += ", optional";
  }
  if (p.reference_only) s += ", a {reference}";
  for (const auto& c : p.checks) s += ", " + c.text;
  return s;
}

}  // namespace dock6d::exec
