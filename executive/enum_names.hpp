// An enum's values by name, from one array of names in the enum's order
// (to_string(Status), to_string(NodeKind)).
#pragma once

#include <cstddef>
#include <string_view>

namespace dock6d::exec {

// names[value], or "?" for a value past the array.
template <class E, std::size_t N>
constexpr std::string_view enum_name(E value, const std::string_view (&names)[N]) {
  const auto i = static_cast<std::size_t>(value);
  return i < N ? names[i] : "?";
}

}  // namespace dock6d::exec
