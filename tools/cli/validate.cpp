// `dock6d validate FILE...`: checks each file with every check its loader
// does, and prints every problem as file:line:column: message; exit 2 if
// any. The kind of file is told by its top-level keys: `mission:`/`tree:` a
// mission, `scenarios:` a scenario file, `faults:` a fault file,
// `ee_T_camera:`/`intrinsics:` a calibration file, and the world file's
// sections (`physics:`, `pivot:`, `camera:`, `noise_profiles:`, ...) a
// world file. Anything else is read as a mission (whose loader names the
// keys it expects).
#include <yaml-cpp/yaml.h>

#include <iostream>
#include <memory>

#include "app/faults.hpp"
#include "app/scenario.hpp"
#include "calibration/calibration_file.hpp"
#include "executive/loader.hpp"
#include "tools/cli/command.hpp"
#include "tools/cli/mission_registry.hpp"
#include "world/sim/world_options.hpp"

namespace dock6d::cli {
namespace {

int count_nodes(const exec::Node& n) {
  int c = 1;
  for (const auto& k : n.children()) c += count_nodes(*k);
  return c;
}

enum class FileKind { kMission, kScenario, kFaults, kWorld, kCalibration };

FileKind kind_of(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const std::exception&) {
    return FileKind::kMission;  // the mission loader reports the syntax error
  }
  if (!root.IsMap()) return FileKind::kMission;
  const auto has = [&](const char* key) { return static_cast<bool>(root[key]); };
  if (has("mission") || has("tree")) return FileKind::kMission;
  if (has("scenarios")) return FileKind::kScenario;
  if (has("faults")) return FileKind::kFaults;
  if (has("ee_T_camera") || has("intrinsics") || has("joint_offsets_rad"))
    return FileKind::kCalibration;
  for (const char* world_key : {"physics", "table", "pivot", "bar", "system_a", "arm",
                                "target_module", "dock", "camera", "noise_profiles"})
    if (has(world_key)) return FileKind::kWorld;
  return FileKind::kMission;
}

// Loads a data file with its own loader; prints ok or the loader's report.
template <typename Load>
bool check_data_file(const std::string& file, const char* what, Load load) {
  try {
    load();
  } catch (const std::exception& e) {
    std::cerr << e.what() << (std::string(e.what()).ends_with("\n") ? "" : "\n");
    return false;
  }
  std::cout << file << ": ok (" << what << ")\n";
  return true;
}

bool validate_one(const std::string& f, const exec::Registry& registry) {
  switch (kind_of(f)) {
    case FileKind::kScenario:
      return check_data_file(f, "scenario file", [&] {
        const auto s = tools::load_scenario_file(f);
        return s.scenarios.size();
      });
    case FileKind::kFaults:
      return check_data_file(f, "fault file", [&] { return tools::load_fault_plan(f); });
    case FileKind::kWorld:
      return check_data_file(f, "world file", [&] { return world::sim::load_world_options(f); });
    case FileKind::kCalibration:
      return check_data_file(f, "calibration file",
                             [&] { return calibration::read_calibration_file(f); });
    case FileKind::kMission:
      break;
  }
  const exec::LoadResult r = exec::load_mission_file(f, registry);
  if (!r.ok()) {
    std::cerr << r.report();
    return false;
  }
  std::cout << f << ": ok (mission '" << r.tree->mission() << "', " << count_nodes(r.tree->root())
            << " nodes)\n";
  return true;
}

int run_validate(const std::vector<std::string>& files) {
  const exec::Registry registry = make_mission_registry();
  bool all_ok = true;
  for (const auto& f : files) all_ok = validate_one(f, registry) && all_ok;
  return all_ok ? kExitSuccess : kExitBadInput;
}

const Command validate_cmd{
    "validate", "Check mission, scenario, fault, world and calibration files without running them",
    [](CLI::App& sub) {
      auto files = std::make_shared<std::vector<std::string>>();
      sub.add_option("files", *files, "files to check (their kind from their top-level keys)")
          ->required();
      return [files] { return run_validate(*files); };
    }};

}  // namespace
}  // namespace dock6d::cli
