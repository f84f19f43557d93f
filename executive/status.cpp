// Names of the statuses, as they appear in traces and tree views.
#include "executive/status.hpp"

#include <cstddef>
#include <iterator>

namespace dock6d::exec {

std::string_view to_string(Status status) {
  constexpr std::string_view kNames[] = {"IDLE", "RUNNING", "SUCCESS", "FAILURE"};
  static_assert(std::size(kNames) == static_cast<std::size_t>(Status::kFailure) + 1);
  const auto i = static_cast<std::size_t>(status);
  return i < std::size(kNames) ? kNames[i] : "?";
}

}  // namespace dock6d::exec
