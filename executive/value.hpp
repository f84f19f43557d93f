// Values that parameters and blackboard entries hold, and how each C++ type
// is named, printed and (optionally) parsed from a mission file.
//
// A value is a std::any plus a pointer to its ValueType (the name shown in
// `dock6d nodes` and in error messages, and the printer used by tree views).
// Built-in types: bool, int, double, string, double[], int[], string[], and
// "any" (the parameter accepts every type; the node receives a `Value`).
//
// Project types (poses, paths, ...) become blackboard/parameter types by
// specializing ValueTraits, e.g. in a skills header:
//
//   template <> struct dock6d::exec::ValueTraits<Eigen::Isometry3d> {
//     static constexpr std::string_view name = "pose";
//     static std::string format(const Eigen::Isometry3d& p);   // one line
//     // Optional: lets a mission write the value literally. Without it the
//     // parameter only accepts "{references}".
//     static bool parse(const YAML::Node& yaml, Eigen::Isometry3d& out);
//   };
//
// Then `.input<Eigen::Isometry3d>("target", "...")` and
// `Output<Eigen::Isometry3d>` work like the built-ins, and the loader checks
// that a reference to a "pose" entry is not fed to a "double" parameter.
#pragma once

#include <yaml-cpp/yaml.h>

#include <any>
#include <string>
#include <string_view>
#include <typeinfo>
#include <vector>

namespace dock6d::exec {

// Specialize for every type stored on the blackboard (see above).
template <class T>
struct ValueTraits;

struct ValueType {
  std::string_view name;
  const std::type_info* type;
  std::string (*format)(const std::any&);
  // Parses a literal from YAML; nullptr if the type has no literal form.
  bool (*parse)(const YAML::Node&, std::any& out);
};

struct Value {
  std::any data;
  const ValueType* type = nullptr;  // nullptr: empty
  bool empty() const { return type == nullptr; }
  std::string format() const { return type ? type->format(data) : std::string("<empty>"); }
  template <class T>
  const T* get_if() const {
    return std::any_cast<T>(&data);
  }
};

namespace detail {
template <class T>
concept HasParse = requires(const YAML::Node& n, T& out) {
  { ValueTraits<T>::parse(n, out) } -> std::convertible_to<bool>;
};
template <class T>
std::string format_any(const std::any& a) {
  return ValueTraits<T>::format(std::any_cast<const T&>(a));
}
template <class T>
bool parse_any(const YAML::Node& n, std::any& out) {
  T v{};
  if (!ValueTraits<T>::parse(n, v)) return false;
  out = std::move(v);
  return true;
}
}  // namespace detail

// The ValueType of T; one object per T in the whole program, so ValueType
// pointers compare equal exactly when the types are the same.
namespace detail {
template <class T>
constexpr auto parser() -> bool (*)(const YAML::Node&, std::any&) {
  if constexpr (HasParse<T>) {
    return &parse_any<T>;
  } else {
    return nullptr;
  }
}
}  // namespace detail

template <class T>
const ValueType& value_type() {
  static const ValueType info{ValueTraits<T>::name, &typeid(T), &detail::format_any<T>,
                              detail::parser<T>()};
  return info;
}
template <>
const ValueType& value_type<Value>();  // "any"

template <class T>
Value make_value(T v) {
  return Value{std::any(std::move(v)), &value_type<T>()};
}

// The built-in value types, in the order `dock6d nodes` documents them.
std::vector<const ValueType*> builtin_value_types();

// Infers a value from a YAML literal: quoted scalars are strings; plain
// scalars are bool (true/false), int, double or else string; a sequence of
// scalars becomes int[], double[] or string[]. Returns an empty Value and
// sets *error (text for "(expected ...)") if the YAML is not such a literal.
Value infer_value(const YAML::Node& yaml, std::string* error);

// Formats a double the shortest way that reads back the same (deterministic).
std::string format_double(double v);

template <>
struct ValueTraits<bool> {
  static constexpr std::string_view name = "bool";
  static std::string format(const bool& v) { return v ? "true" : "false"; }
  static bool parse(const YAML::Node& n, bool& out);
};
template <>
struct ValueTraits<int> {
  static constexpr std::string_view name = "int";
  static std::string format(const int& v) { return std::to_string(v); }
  static bool parse(const YAML::Node& n, int& out);
};
template <>
struct ValueTraits<double> {
  static constexpr std::string_view name = "double";
  static std::string format(const double& v) { return format_double(v); }
  static bool parse(const YAML::Node& n, double& out);
};
template <>
struct ValueTraits<std::string> {
  static constexpr std::string_view name = "string";
  static std::string format(const std::string& v) { return v; }
  static bool parse(const YAML::Node& n, std::string& out);
};
template <>
struct ValueTraits<std::vector<double>> {
  static constexpr std::string_view name = "double[]";
  static std::string format(const std::vector<double>& v);
  static bool parse(const YAML::Node& n, std::vector<double>& out);
};
template <>
struct ValueTraits<std::vector<int>> {
  static constexpr std::string_view name = "int[]";
  static std::string format(const std::vector<int>& v);
  static bool parse(const YAML::Node& n, std::vector<int>& out);
};
template <>
struct ValueTraits<std::vector<std::string>> {
  static constexpr std::string_view name = "string[]";
  static std::string format(const std::vector<std::string>& v);
  static bool parse(const YAML::Node& n, std::vector<std::string>& out);
};

}  // namespace dock6d::exec
