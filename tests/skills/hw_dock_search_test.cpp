// The dock's capture search (skills/nodes/manipulation_nodes.cpp, `dock`
// with search_m): under hardware_like noise the rig turns on its pivot while
// the arm moves and carries the target across the bar, out of the 4 mm
// capture envelope; the dock node then pecks across the bar and latches.
// A seed whose first approach misses (dock_miss: outside the capture
// envelope, in contact) docks, lifts and holds with missions/dock.yaml and
// says it latched on the search; on a tilted dock (C-3 right 8033) a miss ends in
// the air beside the face, and the search starts all the same. (The seeds
// are the ones that miss with the code as it is: a change that makes them
// dock at once needs new ones.)
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/support/dock6d_cli.hpp"
#include "tools/lib/results.hpp"

namespace dock6d {
namespace {

namespace fs = std::filesystem;
const std::string kSrc = DOCK6D_SOURCE_DIR;

fs::path scratch(const std::string& name) {
  const fs::path p = testing::scratch_path("hw", name);
  fs::create_directories(p);
  return p;
}

// missions/dock.yaml (or `mission`, a changed copy of it) on one
// table1.yaml row and seed under hardware_like.
struct HwRun {
  int rc = -1;
  tools::RunSummary summary;
  std::string log, trace;
};
HwRun run_dock(const std::string& row, int seed, const std::string& name, const std::string& mission = "") {
  const fs::path out = scratch(name);
  std::string file = kSrc + "/missions/dock.yaml";
  if (!mission.empty()) {
    file = (out / "dock.yaml").string();
    std::ofstream f(file);
    f << mission;
  }
  HwRun r;
  r.rc = testing::run_dock6d("run " + file + " --world " + kSrc + "/missions/worlds/default.yaml" +
                                 " --noise hardware_like --scenario '" + kSrc + "/missions/scenarios/table1.yaml#" +
                                 row + "' --seed " + std::to_string(seed) + " --out " + (out / "run").string(),
                             out / "log.txt");
  r.summary = tools::read_summary_json((out / "run" / "summary.json").string());
  r.log = testing::read_text(out / "log.txt");
  r.trace = testing::read_text(out / "run" / "trace.jsonl");
  return r;
}
void expect_docked_and_lifted(const HwRun& r) {
  const tools::RunSummary& s = r.summary;
  EXPECT_EQ(r.rc, 0) << s.failure_reason << ": " << s.failure_message;
  EXPECT_EQ(s.status, "success") << s.failure_reason << ": " << s.failure_message;
  EXPECT_TRUE(s.docked && s.lifted) << r.log;
}

TEST(HwDockSearch, HardwareLikeMissDocksOnTheSearch) {
  const HwRun r = run_dock("C-1 near", 1003, "c1near_1003");
  const std::string& log = r.log;
  expect_docked_and_lifted(r);
  EXPECT_LT(r.summary.dock_error_mm, 6.0);
  // It was the search that found the envelope (the plain approach misses here).
  EXPECT_NE(log.find("searching across the bar"), std::string::npos) << log;
  EXPECT_NE(log.find("latched on the search"), std::string::npos) << log;
}

TEST(HwDockSearch, OffByDefault) {
  // Without search_m the dock fails at once with dock_miss, as before.
  std::string mission = testing::read_text(kSrc + "/missions/dock.yaml");
  const std::string key = ", search_m:";
  const auto at = mission.find(key);
  ASSERT_NE(at, std::string::npos) << "missions/dock.yaml no longer sets search_m";
  mission.erase(at, mission.find('}', at) - at);
  const HwRun r = run_dock("C-1 near", 1003, "c1near_1003_nosearch", mission);
  EXPECT_EQ(r.log.find("searching across the bar"), std::string::npos);
  // The first dock fails with dock_miss (the mission's retry may dock later).
  EXPECT_NE(r.trace.find("\"code\":\"dock_miss\""), std::string::npos) << r.log;
}

TEST(HwDockSearch, AMissInTheAirBesideATiltedDockSearchesToo) {
  const HwRun r = run_dock("C-3 right", 8033, "c3right_8033");
  const std::string& log = r.log;
  expect_docked_and_lifted(r);
  EXPECT_NE(log.find("(no contact): searching across the bar"), std::string::npos) << log;
}

// The probe: an approach that ends short of the face without touching (the
// located depth a few mm off: C-3 back, seed 5047, missed this way on every
// attempt until the mission ran out of time) goes on down the axis and
// latches at the touch; with probe_m 0 the same seed misses at the end of
// its first approach.
std::string dock_mission_with(const std::string& dock_params) {
  std::string mission = testing::read_text(kSrc + "/missions/dock.yaml");
  const std::string key = "search_m: 0.028";
  const auto at = mission.find(key);
  if (at == std::string::npos) return "";
  mission.replace(at, key.size(), key + dock_params);
  return mission;
}

TEST(HwDockSearch, AnApproachThatStopsShortGoesOnDownTheAxisAndLatches) {
  const HwRun r = run_dock("C-3 back", 5047, "c3back_5047");
  const std::string& log = r.log;
  expect_docked_and_lifted(r);
  const auto probe = log.find("no contact at the end of the approach: on down the axis up to 6 mm");
  ASSERT_NE(probe, std::string::npos) << log;
  // The next thing the dock node says is that it latched.
  const auto next = log.find("dock[", log.find('\n', probe));
  ASSERT_NE(next, std::string::npos) << log;
  EXPECT_EQ(log.substr(log.find(": ", next) + 2, 8), "latched\n") << log;

  std::string mission = dock_mission_with(", probe_m: 0");
  ASSERT_FALSE(mission.empty()) << "missions/dock.yaml no longer sets search_m: 0.028";
  // The first approach is all this needs to see.
  const auto limit = mission.find("max_time_s: 900");
  if (limit != std::string::npos) mission.replace(limit, 15, "max_time_s: 60");
  const std::string log_off = run_dock("C-3 back", 5047, "c3back_5047_noprobe", mission).log;
  EXPECT_EQ(log_off.find("on down the axis"), std::string::npos) << log_off;
  EXPECT_NE(log_off.find("the docks are not in contact (no contact)"), std::string::npos) << log_off;
}

}  // namespace
}  // namespace dock6d
