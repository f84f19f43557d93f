// The docs that run (issue 17): every ```yaml block and every `dock6d ...`
// command of README.md and missions/README.md is taken from the file and
// checked, so the docs cannot drift from the code.
//
// - A mission-shaped YAML block is validated with `dock6d validate` (a node
//   fragment is wrapped into a mission whose blackboard is the one
//   missions/README.md says the fragments assume).
// - The scripted-harness example (```cpp) is run: its scripts on its
//   mission, its expected status and trace lines, and every node path it
//   names must be a node of that mission.
// - A block of `file:line:column:` errors is what `dock6d validate FILE`
//   prints for that file.
// - A command: its sub-command exists and knows every --option the line
//   names; a concrete short one (validate, tree, nodes, the executive demo)
//   is run in a scratch folder that sees missions/, and must exit 0; for a
//   long one (a robot run, a batch, a benchmark) every file it names exists
//   and every mission it names validates.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <regex>
#include <set>
#include <sstream>

#include "app/mission_run.hpp"
#include "executive/builtin_nodes.hpp"
#include "executive/loader.hpp"
#include "executive/testing/harness.hpp"
#include "skills/skill_nodes.hpp"
#include "tests/support/dock6d_cli.hpp"

namespace dock6d {
namespace {

namespace fs = std::filesystem;
const std::string kSrc = DOCK6D_SOURCE_DIR;
const std::vector<std::string> kDocs = {"README.md", "missions/README.md"};

// What missions/README.md says a fragment's blackboard is ("Nodes").
const char* kFragmentBlackboard =
    "blackboard: {tag_id: 3, battery: 0.9, mode: fast, docked: false}\n";

struct Block {
  std::string doc;  // README.md, missions/README.md
  int line = 0;     // of the opening fence
  std::string lang;
  std::string text;
  std::string where() const { return doc + ":" + std::to_string(line); }
};

std::vector<Block> fenced_blocks(const std::string& doc) {
  std::ifstream in(kSrc + "/" + doc);
  std::vector<Block> out;
  std::string line;
  Block* open = nullptr;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.rfind("```", 0) == 0) {
      if (open) {
        open = nullptr;
      } else {
        out.push_back({doc, n, line.substr(3), ""});
        open = &out.back();
      }
    } else if (open) {
      open->text += line + "\n";
    }
  }
  return out;
}

struct Ran {
  int code = -1;
  std::string output;  // stdout and stderr
};

// Runs `sh -c "cd DIR && COMMAND"` with dock6d's path put for `dock6d`.
Ran shell(const fs::path& dir, const std::string& command) {
  const std::string full = "cd '" + dir.string() + "' && " + command + " 2>&1";
  Ran r;
  FILE* p = popen(full.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  while (std::size_t n = fread(buf, 1, sizeof buf, p)) r.output.append(buf, n);
  const int rc = pclose(p);
  r.code = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  return r;
}

// A scratch folder with missions/ linked in (commands and examples that
// name missions/... find them; their output stays out of the source tree),
// and a folder `examples/` beside the mission files for YAML blocks (links
// to every missions/*.yaml, so a `subtree: {file: ...}` resolves).
class DocsExamples : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(testing::scratch_path("docs_examples", "cwd"));
    fs::create_directories(*dir_ / "examples");
    fs::create_directory_symlink(kSrc + "/missions", *dir_ / "missions");
    for (const auto& e : fs::directory_iterator(kSrc + "/missions"))
      if (e.path().extension() == ".yaml")
        fs::create_symlink(e.path(), *dir_ / "examples" / e.path().filename());
  }
  static void TearDownTestSuite() {
    fs::remove_all(dir_->parent_path());
    delete dir_;
  }
  static fs::path* dir_;
};
fs::path* DocsExamples::dir_ = nullptr;

// The file a YAML block stands for: itself when it has `mission:` (or is a
// scenario or fault file), with
// a name when it has `tree:`, else a node fragment under `tree:`.
std::string as_mission(const std::string& text) {
  if (std::regex_search(text, std::regex(R"((^|\n)mission:)"))) return text;
  // Data files (`dock6d validate` knows them by their top-level key).
  if (std::regex_search(text, std::regex(R"((^|\n)(scenarios|faults):)"))) return text;
  if (std::regex_search(text, std::regex(R"((^|\n)tree:)")))
    return std::string("mission: doc-example\n") + kFragmentBlackboard + text;
  std::string indented;
  std::stringstream in(text);
  for (std::string l; std::getline(in, l);) indented += "  " + l + "\n";
  return std::string("mission: doc-example\n") + kFragmentBlackboard + "tree:\n" + indented;
}

TEST_F(DocsExamples, EveryYamlBlockValidates) {
  int checked = 0;
  for (const auto& doc : kDocs) {
    for (const Block& b : fenced_blocks(doc)) {
      if (b.lang != "yaml") continue;
      const fs::path file = *dir_ / "examples" / ("block_" + std::to_string(checked++) + ".yaml");
      std::ofstream(file) << as_mission(b.text);
      const Ran r = shell(*dir_, std::string(DOCK6D_BINARY) + " validate '" + file.string() + "'");
      EXPECT_EQ(r.code, 0) << b.where() << ": the ```yaml block does not validate:\n"
                           << as_mission(b.text) << r.output;
    }
  }
  EXPECT_GE(checked, 6);  // the docs have that many; an extractor that finds none fails
}

// The pieces of the harness example: its scripts, its mission and what it expects.
struct HarnessExample {
  std::vector<std::pair<std::string, std::string>> scripts;  // type, script
  std::vector<std::array<std::string, 3>> path_scripts;      // type, path, script
  std::string mission;                                       // under the source tree
  std::string expected_status;                               // kSuccess, ...
  std::string lines_for;                                     // the type it checks
  std::vector<std::string> expected_lines;
  std::vector<std::string> paths;  // every "/..." string
};

HarnessExample parse_harness(const std::string& code) {
  HarnessExample h;
  const auto each = [&](const std::string& re, const std::function<void(const std::smatch&)>& f) {
    const std::regex r(re);
    for (auto it = std::sregex_iterator(code.begin(), code.end(), r); it != std::sregex_iterator();
         ++it)
      f(*it);
  };
  // Scripts in the order written (a later one replaces an earlier one),
  // including those of a `for (const char* t : {...}) h.script(t, "...")` loop.
  std::vector<std::pair<long, std::pair<std::string, std::string>>> scripts;
  each(R"re(h\.script\("([^"]+)",\s*"([^"]*)"\))re", [&](const std::smatch& m) {
    scripts.push_back({m.position(0), {m[1], m[2]}});
  });
  each(R"re(for \(const char\* t : \{([^}]*)\}\)\s*h\.script\(t,\s*"([^"]*)"\))re",
       [&](const std::smatch& m) {
         const std::string list = m[1];
         const std::regex name(R"re("([^"]+)")re");
         for (auto it = std::sregex_iterator(list.begin(), list.end(), name);
              it != std::sregex_iterator(); ++it)
           scripts.push_back({m.position(0), {(*it)[1], m[2]}});
       });
  std::stable_sort(scripts.begin(), scripts.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [pos, s] : scripts) h.scripts.push_back(s);
  each(R"re(h\.script_path\("([^"]+)",\s*"([^"]+)",\s*"([^"]*)"\))re", [&](const std::smatch& m) {
    h.path_scripts.push_back({m[1], m[2], m[3]});
  });
  each(R"re(run_file\(DOCK6D_SOURCE_DIR\s*"([^"]+)"\))re",
       [&](const std::smatch& m) { h.mission = m[1]; });
  each(R"re(EXPECT_EQ\(r\.status,\s*Status::(\w+)\))re",
       [&](const std::smatch& m) { h.expected_status = m[1]; });
  each(R"re(lines_for\("([^"]+)"\))re", [&](const std::smatch& m) { h.lines_for = m[1]; });
  const auto vec = code.find("std::vector<std::string>{");
  if (vec != std::string::npos) {
    const std::string list = code.substr(vec, code.find('}', vec) - vec);
    const std::regex s(R"re("([^"]+)")re");
    for (auto it = std::sregex_iterator(list.begin(), list.end(), s); it != std::sregex_iterator();
         ++it)
      h.expected_lines.push_back((*it)[1]);
  }
  each(R"re("(/[^" ]+)[^"]*")re", [&](const std::smatch& m) {
    if (m[1].str().rfind("/missions/", 0) != 0) h.paths.push_back(m[1]);
  });
  return h;
}

void node_paths(const exec::Node& n, std::set<std::string>& out) {
  out.insert(n.path());
  for (const auto& c : n.children()) node_paths(*c, out);
}

TEST_F(DocsExamples, HarnessExampleRunsAsWritten) {
  int examples = 0;
  for (const Block& b : fenced_blocks("missions/README.md")) {
    if (b.lang != "cpp" || b.text.find("MissionHarness") == std::string::npos) continue;
    ++examples;
    const HarnessExample ex = parse_harness(b.text);
    ASSERT_FALSE(ex.mission.empty()) << b.where();
    ASSERT_FALSE(ex.scripts.empty()) << b.where();
    // Every node path it names is a node of its mission.
    const exec::Registry registry = tools::make_robot_registry(skills::unbound_skill_context());
    const exec::LoadResult loaded = exec::load_mission_file(kSrc + ex.mission, registry);
    ASSERT_TRUE(loaded.ok()) << loaded.report();
    std::set<std::string> paths;
    node_paths(loaded.tree->root(), paths);
    ASSERT_FALSE(ex.paths.empty());
    for (const auto& p : ex.paths)
      EXPECT_TRUE(paths.count(p)) << b.where() << ": " << p << " is not a node of " << ex.mission;
    // And it runs as the example says.
    exec::testing::MissionHarness h([&](exec::Registry& r) {
      exec::register_builtin_nodes(r);
      skills::register_skill_nodes(r, skills::unbound_skill_context());
    });
    for (const auto& [type, script] : ex.scripts) h.script(type, script);
    for (const auto& [type, path, script] : ex.path_scripts) h.script_path(type, path, script);
    const exec::RunResult r = h.run_file(kSrc + ex.mission);
    if (ex.expected_status == "kSuccess") {
      EXPECT_EQ(r.status, exec::Status::kSuccess) << b.where();
    } else if (ex.expected_status == "kFailure") {
      EXPECT_EQ(r.status, exec::Status::kFailure) << b.where();
    }
    if (!ex.lines_for.empty()) {
      EXPECT_EQ(h.trace().lines_for(ex.lines_for), ex.expected_lines) << b.where();
    }
  }
  EXPECT_EQ(examples, 1);
}

TEST_F(DocsExamples, ErrorBlocksAreWhatValidatePrints) {
  const std::regex error_line(R"(^(missions/\S+\.yaml):\d+:\d+: .*)");
  int blocks = 0;
  for (const auto& doc : kDocs) {
    for (const Block& b : fenced_blocks(doc)) {
      std::smatch m;
      std::stringstream in(b.text);
      std::vector<std::string> lines;
      std::string file;
      bool all = true;
      for (std::string l; std::getline(in, l);) {
        if (!std::regex_match(l, m, error_line))
          all = false;
        else
          file = m[1];
        lines.push_back(l);
      }
      if (!b.lang.empty() || lines.empty() || !all) continue;
      ++blocks;
      const Ran r = shell(*dir_, std::string(DOCK6D_BINARY) + " validate " + file);
      EXPECT_EQ(r.code, 2) << b.where();
      for (const auto& l : lines)
        EXPECT_NE(r.output.find(l), std::string::npos)
            << b.where() << ": `dock6d validate " << file << "` does not print\n"
            << l << "\nit prints:\n"
            << r.output;
    }
  }
  EXPECT_GE(blocks, 1);
}

struct Command {
  std::string where;
  std::string text;  // from `dock6d` on, comment removed
};

// A trailing `# comment` (a '#' after a space, outside quotes) removed.
std::string without_comment(const std::string& line) {
  char quote = 0;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '\'' || c == '"') {
      quote = c;
    } else if (c == '#' && i > 0 && line[i - 1] == ' ') {
      std::string s = line.substr(0, i);
      while (!s.empty() && s.back() == ' ') s.pop_back();
      return s;
    }
  }
  return line;
}

std::vector<Command> doc_commands() {
  std::vector<Command> out;
  const std::regex inline_cmd(R"(`(dock6d [^`]+)`)");
  for (const auto& doc : kDocs) {
    std::ifstream in(kSrc + "/" + doc);
    bool fenced = false;
    std::string lang;
    std::string text;
    int start = 0;
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
      const std::string where = doc + ":" + std::to_string(n);
      if (line.rfind("```", 0) == 0) {
        fenced = !fenced;
        lang = fenced ? line.substr(3) : "";
        continue;
      }
      if (fenced) {
        if (!lang.empty()) continue;
        for (const char* prefix : {"build/dock6d ", "dock6d "})
          if (line.rfind(prefix, 0) == 0)
            out.push_back({where, without_comment(line.substr(line.find("dock6d ")))});
        continue;
      }
      // Inline spans may wrap: join a paragraph's lines first.
      if (line.empty()) {
        for (auto it = std::sregex_iterator(text.begin(), text.end(), inline_cmd);
             it != std::sregex_iterator(); ++it)
          out.push_back({doc + ":" + std::to_string(start), (*it)[1]});
        text.clear();
      } else {
        if (text.empty()) start = n;
        text += line + " ";
      }
    }
  }
  return out;
}

std::vector<std::string> words(const std::string& s) {
  std::vector<std::string> out;
  std::string w;
  char quote = 0;
  for (char c : s) {
    if (quote) {
      if (c == quote)
        quote = 0;
      else
        w += c;
    } else if (c == '\'' || c == '"') {
      quote = c;
    } else if (c == ' ') {
      if (!w.empty()) out.push_back(w), w.clear();
    } else {
      w += c;
    }
  }
  if (!w.empty()) out.push_back(w);
  return out;
}

bool has_placeholder(const std::string& cmd) {
  return cmd.find('[') != std::string::npos || cmd.find("...") != std::string::npos ||
         std::regex_search(cmd, std::regex(R"(\b[A-Z]{2,}\b)"));
}

TEST_F(DocsExamples, EveryCommandParsesAndTheShortOnesRun) {
  const std::vector<Command> commands = doc_commands();
  ASSERT_GE(commands.size(), 10u);
  const std::string bin = DOCK6D_BINARY;
  for (const Command& c : commands) {
    const std::vector<std::string> w = words(c.text);
    ASSERT_GE(w.size(), 2u) << c.where;
    std::string sub = w[1];
    if ((sub == "bench" || sub == "calibrate") && w.size() > 2) sub += " " + w[2];
    // The sub-command and every option the line names.
    const Ran help = shell(*dir_, bin + (sub[0] == '-' ? std::string() : " " + sub) + " --help");
    ASSERT_EQ(help.code, 0) << c.where << ": `dock6d " << sub << "` is not a sub-command\n"
                            << help.output;
    for (std::string word : w) {
      word.erase(std::remove(word.begin(), word.end(), '['), word.end());
      word.erase(std::remove(word.begin(), word.end(), ']'), word.end());
      if (word.rfind("--", 0) != 0) continue;
      word = word.substr(0, word.find('='));
      EXPECT_NE(help.output.find(word), std::string::npos)
          << c.where << ": `dock6d " << sub << "` has no option " << word;
    }
    // A placeholder, or a sub-command named alone in the text: parsed only.
    if (has_placeholder(c.text)) continue;
    if (w.size() == 2 && sub != "nodes" && sub != "--version") continue;
    const bool is_demo = c.text.find("demo_executive.yaml") != std::string::npos;
    const bool short_run = sub == "validate" || sub == "nodes" || sub == "--version" ||
                           (sub == "tree" && c.text.find("--trace") == std::string::npos) ||
                           (sub == "run" && is_demo);
    if (short_run) {
      const Ran r = shell(*dir_, bin + c.text.substr(c.text.find(' ')));
      EXPECT_EQ(r.code, 0) << c.where << ": `" << c.text << "` exited " << r.code << "\n"
                           << r.output.substr(0, 2000);
      continue;
    }
    // A long one: the files it names exist, scenario rows are in their file,
    // missions validate.
    for (const std::string& word : w) {
      if (word.rfind("missions/", 0) != 0) continue;
      const std::string path = word.substr(0, word.find('#'));
      ASSERT_TRUE(fs::exists(*dir_ / path)) << c.where << ": " << path << " does not exist";
      if (word.find('#') != std::string::npos) {
        const std::string row = word.substr(word.find('#') + 1);
        EXPECT_NE(testing::read_text(*dir_ / path).find("name: " + row), std::string::npos)
            << c.where << ": no scenario '" << row << "' in " << path;
      } else if (word.find("/scenarios/") == std::string::npos &&
                 word.find("/worlds/") == std::string::npos &&
                 word.find("/faults/") == std::string::npos) {
        const Ran r = shell(*dir_, bin + " validate " + path);
        EXPECT_EQ(r.code, 0) << c.where << ": " << path << " does not validate\n" << r.output;
      }
    }
  }
}

}  // namespace
}  // namespace dock6d
