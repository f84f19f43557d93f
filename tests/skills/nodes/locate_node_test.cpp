// `locate` when the marker is in view and the tag is not (skills/nodes/
// locate_node.cpp): the camera moves to a view from which the tag is
// predicted wholly in the image and clear of the arm's own links
// (skills/locate/view_choice.hpp), and a retry after target_lost starts
// from a view the failed attempt did not look from. C-1 near of
// missions/scenarios/table1_jitter.yaml, hardware_like, seed 20001: after
// centring, the tag's lower edge is out of the image and behind the arm's
// end module.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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
  std::vector<double> ends_s;         // ... and when
  std::string log;
  fs::path run;
};

// The joint readings (telemetry.csv) at the first row at or after t_s.
std::vector<double> joints_at(const fs::path& run, double t_s) {
  std::istringstream csv(testing::read_text(run / "telemetry.csv"));
  std::string line;
  std::getline(csv, line);  // header: t_s, rig, wheel, q0_rad ... q5_rad, ...
  while (std::getline(csv, line)) {
    std::vector<double> v;
    std::istringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');)
      v.push_back(cell.empty() ? NAN : std::stod(cell));
    if (v.size() >= 9 && v[0] >= t_s - 1e-9) return {v.begin() + 3, v.begin() + 9};
  }
  return {};
}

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
  r.run = dir / "run";
  std::istringstream trace(testing::read_text(dir / "run" / "trace.jsonl"));
  for (std::string line; std::getline(trace, line);) {
    const auto e = nlohmann::json::parse(line);
    if (e["node"].get<std::string>().find("/locate[") == std::string::npos) continue;
    if (e["status"] == "SUCCESS") r.outcomes.push_back("SUCCESS");
    if (e["status"] == "FAILURE") r.outcomes.push_back(e["reason"]["code"].get<std::string>());
    if (e["status"] == "SUCCESS" || e["status"] == "FAILURE") r.ends_s.push_back(e["t"]);
  }
  return r;
}

TEST(LocateViewChange, TheTagBehindTheArmIsLocatedFromAClearView) {
  const LocateRun r = run_with("locate: {out: target, samples: 6}", "clear_view");
  EXPECT_EQ(r.outcomes, (std::vector<std::string>{"SUCCESS"})) << r.log;
  // From the centred view the tag (as guessed) is partly behind the arm; the
  // candidates with it so are left out, and the one taken is aimed at the
  // marker.
  const std::size_t move = r.log.find("the camera moves to aimed at the marker");
  ASSERT_NE(move, std::string::npos) << r.log;
  const std::string line = r.log.substr(move, r.log.find('\n', move) - move);
  EXPECT_EQ(line.find(" 0 with the tag (as guessed) behind the arm's links"), std::string::npos)
      << line;
  EXPECT_NE(line.find("% behind the arm (module 1"), std::string::npos) << line;
}

TEST(LocateViewChange, ARetryAfterTargetLostStartsFromAnotherView) {
  // Lost before a view change could act (timeout_s under reframe_after_s):
  // the first attempt fails where centring left the camera. The retry comes
  // back there (stow, search, centre) and moves on at once.
  const LocateRun r =
      run_with("locate: {out: target, samples: 6, timeout_s: 1.5, reframe_after_s: 2}", "retry");
  ASSERT_EQ(r.outcomes, (std::vector<std::string>{"target_lost", "SUCCESS"})) << r.log;
  EXPECT_NE(r.log.find("the view of a failed look: the camera moves to"), std::string::npos)
      << r.log;
  // The joints of the failed look and of the successful one differ.
  const std::vector<double> failed = joints_at(r.run, r.ends_s[0]);
  const std::vector<double> located = joints_at(r.run, r.ends_s[1]);
  ASSERT_EQ(failed.size(), 6u);
  ASSERT_EQ(located.size(), 6u);
  double moved = 0;
  for (int i = 0; i < 6; ++i) moved = std::max(moved, std::abs(failed[i] - located[i]));
  EXPECT_GT(moved, 0.05) << "rad";
}

TEST(LocateViewChange, WithoutTheViewChangeEveryAttemptIsLost) {
  // The same placement with the view change off: what every attempt did
  // before the camera stepped back.
  const LocateRun r =
      run_with("locate: {out: target, samples: 6, timeout_s: 4, reframe_after_s: 0}", "no_move");
  EXPECT_EQ(r.outcomes, (std::vector<std::string>{"target_lost", "target_lost", "target_lost"}))
      << r.log;
}

}  // namespace
}  // namespace dock6d
