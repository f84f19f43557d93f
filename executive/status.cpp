// Names of the statuses, as they appear in traces and tree views.
#include "executive/status.hpp"

#include <cstddef>
#include <iterator>

#include "executive/enum_names.hpp"

namespace dock6d::exec {

std::string_view to_string(Status status) {
  constexpr std::string_view kNames[] = {"IDLE", "RUNNING", "SUCCESS", "FAILURE"};
  static_assert(std::size(kNames) == static_cast<std::size_t>(Status::kFailure) + 1);
  return enum_name(status, kNames);
}

const std::vector<GeneralFailureCode>& general_failure_codes() {
  static const std::vector<GeneralFailureCode> all = {
      {codes::kBlackboardMissing, "any node",
       "a blackboard entry it reads is not there (the loader rules out most)"},
      {codes::kBlackboardType, "any node", "a blackboard entry it reads holds another type"},
      {codes::kPreconditionFailed, "any node", "its failure_if entry was true"},
      {codes::kCheckFailed, "every condition", "the condition is false"},
      {codes::kMissionTimeout, "the tree", "max_time_s of mission time passed"},
      {codes::kInterrupted, "the run", "SIGINT or SIGTERM stopped it"},
      {codes::kSafetyStop, "the run",
       "the safety envelope stopped the robot (summary reason `safety_stop: <cause>`)"},
      {codes::kModuleDead, "the run",
       "a module stopped answering (hardware: silent on the bus for module_timeout_s)"},
  };
  return all;
}

}  // namespace dock6d::exec
