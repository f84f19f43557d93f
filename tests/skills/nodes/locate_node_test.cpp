// `locate` when the marker is in view and the tag is not (skills/nodes/
// locate_node.cpp): the camera steps back along its optical axis, and a
// retry after target_lost steps back farther than the attempt that failed.
// C-1 near of missions/scenarios/table1_jitter.yaml, hardware_like, seed
// 20001: after centring the tag's lower edge is out of the image. With
// steps of 10 mm the first attempt's step is too short (target_lost), the
// retry's 20 mm brings the tag in.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "tests/support/dock6d_cli.hpp"

namespace dock6d {
namespace {

namespace fs = std::filesystem;
const std::string kSrc = DOCK6D_SOURCE_DIR;

struct LocateRun {
  std::vector<std::string> outcomes;  // each locate's end: its status, or its failure code
  std::string log;
};

LocateRun run_with(const std::string& locate, const std::string& name) {
  const fs::path dir = testing::scratch_path("locate", name);
  fs::create_directories(dir);
  std::ofstream(dir / "mission.yaml")
      << "mission: locate_retry\ntick_period_s: 0.02\nmax_time_s: 300\ntree:\n  retry:\n"
         "    attempts: 3\n    child:\n      sequence:\n        - stow: {}\n"
         "        - search: {direction: 1}\n        - center: {mode: jump, delta_px: 12}\n"
         "        - "
      << locate << "\n";
  testing::run_dock6d("run " + (dir / "mission.yaml").string() + " --scenario '" + kSrc +
                          "/missions/scenarios/table1_jitter.yaml#C-1 near' --seed 20001 --noise "
                          "hardware_like --out " +
                          (dir / "run").string(),
                      dir / "log.txt");
  LocateRun r;
  r.log = testing::read_text(dir / "log.txt");
  std::istringstream trace(testing::read_text(dir / "run" / "trace.jsonl"));
  for (std::string line; std::getline(trace, line);) {
    const auto e = nlohmann::json::parse(line);
    if (e["node"].get<std::string>().find("/locate[") == std::string::npos) continue;
    if (e["status"] == "SUCCESS") r.outcomes.push_back("SUCCESS");
    if (e["status"] == "FAILURE") r.outcomes.push_back(e["reason"]["code"].get<std::string>());
  }
  return r;
}

TEST(LocateStepBack, ARetryAfterTargetLostStepsBackFarther) {
  const LocateRun r =
      run_with("locate: {out: target, samples: 6, timeout_s: 4, step_back_m: 0.01}", "steps");
  EXPECT_EQ(r.outcomes, (std::vector<std::string>{"target_lost", "SUCCESS"})) << r.log;
  const std::size_t first = r.log.find("the camera steps back 10 mm");
  const std::size_t second = r.log.find("the camera steps back 20 mm");
  ASSERT_NE(first, std::string::npos) << r.log;
  ASSERT_NE(second, std::string::npos) << r.log;
  EXPECT_LT(first, second);
}

TEST(LocateStepBack, WithoutTheStepEveryAttemptIsLost) {
  // The same placement with the step off: what every attempt did before.
  const LocateRun r =
      run_with("locate: {out: target, samples: 6, timeout_s: 4, reframe_after_s: 0}", "no_step");
  EXPECT_EQ(r.outcomes, (std::vector<std::string>{"target_lost", "target_lost", "target_lost"}))
      << r.log;
}

}  // namespace
}  // namespace dock6d
