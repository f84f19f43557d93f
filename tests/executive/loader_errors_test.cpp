// The loader's errors: a table of broken mission files and the exact
// messages they must produce (file:line:column: what is wrong (expected ...)).
#include <gtest/gtest.h>

#include "executive/loader.hpp"
#include "tests/executive/exec_test_nodes.hpp"

namespace dock6d::exec::test {
namespace {

struct Case {
  const char* name;
  const char* text;
  std::vector<std::string> expected;
};

const Case kCases[] = {
#include "tests/executive/loader_cases.inc"
};

class BrokenFile : public ::testing::TestWithParam<Case> {};

TEST_P(BrokenFile, GivesExactlyTheseMessages) {
  Registry r;
  register_builtin_nodes(r);
  const LoadResult res = load_mission_text(GetParam().text, "bad.yaml", r);
  EXPECT_FALSE(res.ok());
  std::vector<std::string> got;
  for (const auto& d : res.diagnostics) got.push_back(d.to_string());
  EXPECT_EQ(got, GetParam().expected);
  for (const auto& line : got) EXPECT_NE(line.find("(expected "), std::string::npos) << line;
}

INSTANTIATE_TEST_SUITE_P(Table, BrokenFile, ::testing::ValuesIn(kCases),
                         [](const auto& info) { return std::string(info.param.name); });

// Loads with the built-in nodes.
class Loader : public ::testing::Test {
 protected:
  Loader() { register_builtin_nodes(r); }
  Registry r;
};

// The load's only diagnostic, or all of them when there is not exactly one.
std::string only_diagnostic(const LoadResult& res) {
  if (res.diagnostics.size() == 1) return res.diagnostics[0].to_string();
  return std::to_string(res.diagnostics.size()) + " diagnostics:\n" + res.report();
}

TEST_F(Loader, NestingDeeperThanTheLimitIsOneError) {
  std::string text = "mission: deep\ntree:\n";
  std::string indent = "  ";
  for (int i = 0; i < 70; ++i) {
    text += indent + "inverter:\n" + indent + "  child:\n";
    indent += "    ";
  }
  text += indent + "wait: {duration_s: 1}\n";
  const LoadResult res = load_mission_text(text, "deep.yaml", r);
  EXPECT_EQ(only_diagnostic(res),
            "deep.yaml:131:259: nesting too deep (expected at most 64 levels of nodes)");
}

TEST_F(Loader, CountsNodesAcrossTheWholeMission) {
  std::string text = "mission: big\ntree:\n  sequence:\n";
  for (int i = 0; i < 20; ++i) text += "    - wait: {duration_s: 1}\n";
  LoadOptions o;
  o.max_nodes = 10;
  const LoadResult res = load_mission_text(text, "big.yaml", r, o);
  EXPECT_EQ(only_diagnostic(res), "big.yaml:13:7: too many nodes (expected at most 10)");
}

TEST_F(Loader, AnUnreadableFileIsADiagnostic) {
  const LoadResult res = load_mission_file("/nonexistent/m.yaml", r);
  EXPECT_EQ(only_diagnostic(res),
            "/nonexistent/m.yaml:1:1: cannot read file (expected an existing mission file)");
}

TEST_F(Loader, AValidMissionLoadsWithSettingsAndLabels) {
  const LoadResult res = load_mission_text(R"(mission: ok
tick_period_s: 0.02
max_time_s: 5
blackboard: {n: 1, xs: [1, 2.5], names: [a, b], on: true}
tree:
  sequence:
    - wait: {name: settle, duration_s: 0.1}
    - set: {key: out, value: "{xs}"}
)",
                                           "ok.yaml", r);
  ASSERT_TRUE(res.ok()) << res.report();
  EXPECT_EQ(res.tree->mission(), "ok");
  EXPECT_DOUBLE_EQ(res.tree->tick_period_s, 0.02);
  EXPECT_DOUBLE_EQ(res.tree->max_time_s, 5);
  EXPECT_EQ(res.tree->root().children()[0]->path(), "/sequence/settle[0]");
  EXPECT_EQ(res.tree->root().children()[0]->summary(), "duration_s=0.1");
  EXPECT_EQ(res.tree->blackboard().find("xs")->type->name, "double[]");
  EXPECT_EQ(res.tree->blackboard().find("names")->type->name, "string[]");
}

TEST(DidYouMean, SuggestsOnlyCloseNames) {
  EXPECT_EQ(did_you_mean("serch", {"search", "dock", "sequence"}), "search");
  EXPECT_EQ(did_you_mean("xyz", {"search", "dock"}), "");
}

TEST(DidYouMean, AnAdjacentTranspositionIsOneEdit) {
  // "wiat" is "wait" with two letters swapped; "lift" is two substitutions.
  EXPECT_EQ(did_you_mean("wiat", {"lift", "wait"}), "wait");
  EXPECT_EQ(did_you_mean("wiat", {"wait", "lift"}), "wait");
  EXPECT_EQ(did_you_mean("sequnece", {"sequence", "search"}), "sequence");
}

}  // namespace
}  // namespace dock6d::exec::test
