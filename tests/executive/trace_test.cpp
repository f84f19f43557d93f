// Traces: the JSON line format, determinism (two runs, same bytes), the
// ASCII and DOT views.
#include "executive/trace.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "executive/loader.hpp"
#include "tests/executive/exec_test_nodes.hpp"

namespace dock6d::exec::test {
namespace {

const std::string kDemo = std::string(DOCK6D_SOURCE_DIR) + "/missions/demo_executive.yaml";

std::string run_to_jsonl(const std::string& path) {
  Registry r;
  register_builtin_nodes(r);
  LoadResult loaded = load_mission_file(path, r);
  EXPECT_TRUE(loaded.ok()) << loaded.report();
  std::ostringstream out;
  JsonlTraceWriter writer(out);
  loaded.tree->context().add_sink(&writer);
  loaded.tree->context().set_log([](std::string_view, const Node&, std::string_view) {});
  run_simulated(*loaded.tree);
  return out.str();
}

// A parallel whose second branch fails (halting the first).
const char* kParallelFail = R"(mission: t
tick_period_s: 0.25
tree:
  parallel:
    - wait: {duration_s: 10}
    - sequence:
        - wait: {duration_s: 0.25}
        - fail: {code: target_lost, message: "tag \"3\" gone"}
)";

TEST(Trace, TwoRunsOfTheDemoWriteTheSameBytes) {
  const std::string a = run_to_jsonl(kDemo);
  const std::string b = run_to_jsonl(kDemo);
  EXPECT_GT(a.size(), 1000u);
  EXPECT_EQ(a, b);
}

// A node that succeeds shows what it wrote: each output parameter's entry,
// its type and its value as `dock6d` formats it; a failure shows none.
TEST(Trace, ASuccessCarriesTheNodesOutputs) {
  Registry r;
  register_builtin_nodes(r);
  LoadResult loaded = load_mission_text(R"(mission: outputs
blackboard: {n: 1}
tree:
  sequence:
    - set: {key: gain, value: 0.25}
    - increment: {key: n}
    - check: {key: "{n}", op: eq, value: 5}
)",
                                        "t.yaml", r);
  ASSERT_TRUE(loaded.ok()) << loaded.report();
  std::ostringstream out;
  JsonlTraceWriter writer(out);
  loaded.tree->context().add_sink(&writer);
  run_simulated(*loaded.tree);
  EXPECT_EQ(
      out.str(),
      R"({"t":0,"node":"/sequence/set[0]","status":"SUCCESS","outputs":{"key":{"entry":"gain","type":"double","value":"0.25"}}}
{"t":0,"node":"/sequence/increment[1]","status":"SUCCESS","outputs":{"key":{"entry":"n","type":"int","value":"2"}}}
{"t":0,"node":"/sequence/check[2]","status":"FAILURE","reason":{"code":"check_failed","message":"n = 2, expected eq 5","node":"/sequence/check[2]"}}
{"t":0,"node":"/sequence","status":"FAILURE","reason":{"code":"check_failed","message":"n = 2, expected eq 5","node":"/sequence/check[2]"}}
)");
}

TEST(Trace, JsonLinesCarryTimeNodeStatusAndReason) {
  Registry r;
  register_builtin_nodes(r);
  LoadResult loaded = load_mission_text(kParallelFail, "t.yaml", r);
  ASSERT_TRUE(loaded.ok()) << loaded.report();
  std::ostringstream out;
  JsonlTraceWriter writer(out);
  loaded.tree->context().add_sink(&writer);
  run_simulated(*loaded.tree);
  EXPECT_EQ(out.str(),
            R"({"t":0,"node":"/parallel/wait[0]","status":"RUNNING"}
{"t":0,"node":"/parallel/sequence[1]/wait[0]","status":"RUNNING"}
{"t":0,"node":"/parallel/sequence[1]","status":"RUNNING"}
{"t":0,"node":"/parallel","status":"RUNNING"}
{"t":0.25,"node":"/parallel/sequence[1]/wait[0]","status":"SUCCESS"}
{"t":0.25,"node":"/parallel/sequence[1]/fail[1]","status":"FAILURE","reason":{"code":"target_lost","message":"tag \"3\" gone","node":"/parallel/sequence[1]/fail[1]"}}
{"t":0.25,"node":"/parallel/sequence[1]","status":"FAILURE","reason":{"code":"target_lost","message":"tag \"3\" gone","node":"/parallel/sequence[1]/fail[1]"}}
{"t":0.25,"node":"/parallel/wait[0]","status":"IDLE","halted":true}
{"t":0.25,"node":"/parallel","status":"FAILURE","reason":{"code":"target_lost","message":"tag \"3\" gone","node":"/parallel/sequence[1]/fail[1]"}}
)");
  EXPECT_EQ(render_ascii(loaded.tree->root()),
            R"(parallel                                                 FAILURE target_lost
|-- wait[0] duration_s=10                                HALTED
`-- sequence[1]                                          FAILURE target_lost
    |-- wait[0] duration_s=0.25                          SUCCESS
    `-- fail[1] code=target_lost message="tag "3" gone"  FAILURE target_lost: tag "3" gone
)");
  const std::string dot = render_dot(loaded.tree->root(), "t");
  EXPECT_EQ(dot.rfind("digraph \"t\" {\n", 0), 0u);
  EXPECT_NE(dot.find("n0 -> n1;"), std::string::npos);
  EXPECT_NE(dot.find("n2 -> n4;"), std::string::npos);
  EXPECT_NE(dot.find(R"(n4 [label="fail[1]\ncode=target_lost message=\"tag \"3\" gone\"\nFAILURE)"),
            std::string::npos)
      << dot;
  EXPECT_NE(dot.find("fillcolor=lightgrey"), std::string::npos);  // the halted wait
}

// `dock6d tree --trace`: the statuses read back from a trace.jsonl, shown
// on a freshly loaded tree that never ran, match the view of the tree that did.
TEST(Trace, ATraceFileReplaysOntoAFreshTree) {
  Registry r;
  register_builtin_nodes(r);
  const char* text = kParallelFail;
  LoadResult ran = load_mission_text(text, "t.yaml", r);
  ASSERT_TRUE(ran.ok()) << ran.report();
  const std::string path = ::testing::TempDir() + "/replay_trace.jsonl";
  {
    JsonlTraceFile file(path);
    ASSERT_TRUE(file.is_open());
    ran.tree->context().add_sink(&file);
    run_simulated(*ran.tree);
  }
  const TraceStatuses statuses = read_trace_statuses(path);
  EXPECT_EQ(statuses.at("/parallel/sequence[1]/fail[1]").reason.code, "target_lost");
  EXPECT_TRUE(statuses.at("/parallel/wait[0]").halted);
  LoadResult fresh = load_mission_text(text, "t.yaml", r);
  ASSERT_TRUE(fresh.ok());
  EXPECT_NE(render_ascii(fresh.tree->root()), render_ascii(ran.tree->root()));  // all IDLE
  EXPECT_EQ(render_ascii(fresh.tree->root(), statuses), render_ascii(ran.tree->root()));
  EXPECT_NE(render_dot(fresh.tree->root(), "t", &statuses).find("fillcolor=salmon"),
            std::string::npos);
  // Not a trace: file:line:1 and what was expected.
  const std::string bad = ::testing::TempDir() + "/bad_trace.jsonl";
  {
    std::ofstream(bad) << R"({"t":0,"node":"/a","status":"SUCCESS"})"
                       << "\n"
                       << "oops\n";
  }
  try {
    read_trace_statuses(bad);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(
        std::string(e.what()).rfind(bad + ":2:1: not a JSON object (expected a trace event", 0), 0u)
        << e.what();
  }
  EXPECT_THROW(read_trace_statuses(::testing::TempDir() + "/no_such_trace.jsonl"),
               std::runtime_error);
}

}  // namespace
}  // namespace dock6d::exec::test
