// dock6d view in a real browser: a short real run, its replay page loaded in
// headless Chromium at #t=T. The page must raise no errors, its tree panel
// must show the statuses and counts the trace holds at T, its 3D end dock
// must be forward kinematics of telemetry's joint angles at T (within
// 1 mm), and its screenshot must not be blank. The same for a batch index.
#include "app/replay/replay.hpp"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <regex>
#include <sstream>

#include "app/batch.hpp"
#include "app/results.hpp"
#include "tests/support/dock6d_cli.hpp"
#include "world/kinematics/chain_kinematics.hpp"
#include "world/sim/world_options.hpp"

namespace dock6d::tools {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::read_text;
using testing::run_dock6d;
using testing::scratch_path;

const fs::path kSource = DOCK6D_SOURCE_DIR;

std::string chromium() {
  for (const char* p : {"/usr/bin/chromium", "/usr/bin/chromium-browser"})
    if (fs::exists(p)) return p;
  return "";
}

// Runs headless Chromium on `url` (a virtual-time budget for the page's
// scripts), with the DOM to `dom` or a PNG screenshot to `png`; stderr (the
// browser's console log) to `log`. Returns the exit code.
int run_chromium(const std::string& url, const fs::path& profile, const fs::path& log,
                 const fs::path& dom, const fs::path& png = {}) {
  std::ostringstream cmd;
  cmd << chromium() << " --headless --no-sandbox --disable-dev-shm-usage --no-first-run"
      << " --enable-unsafe-swiftshader --mute-audio"
      << " --enable-logging=stderr --v=0 --user-data-dir='" << profile.string() << "'"
      << " --virtual-time-budget=8000 --window-size=1400,1200";
  if (!png.empty())
    cmd << " --screenshot='" << png.string() << "' '" << url << "' > /dev/null";
  else
    cmd << " --dump-dom '" << url << "' > '" << dom.string() << "'";
  cmd << " 2> '" << log.string() << "'";
  const int rc = std::system(cmd.str().c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string unescape_html(std::string s) {
  const std::pair<const char*, const char*> map[] = {
      {"&lt;", "<"}, {"&gt;", ">"}, {"&quot;", "\""}, {"&#39;", "'"}, {"&amp;", "&"}};
  for (const auto& [from, to] : map)
    for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + 1))
      s.replace(at, std::string(from).size(), to);
  return s;
}

// The text inside <pre id="ID" ...>...</pre> of a dumped DOM.
std::string pre_text(const std::string& dom, const std::string& id) {
  const std::size_t open = dom.find("id=\"" + id + "\"");
  if (open == std::string::npos) return "<missing>";
  const std::size_t start = dom.find('>', open) + 1;
  return unescape_html(dom.substr(start, dom.find("</pre>", start) - start));
}

struct ShownNode {
  std::string status;
  int ticks = 0, successes = 0, failures = 0;
};
std::map<std::string, ShownNode> tree_panel(const std::string& dom) {
  std::map<std::string, ShownNode> out;
  const std::regex li(
      "<li data-path=\"([^\"]*)\" data-status=\"([A-Z]+)\" data-ticks=\"(\\d+)\" "
      "data-successes=\"(\\d+)\" data-failures=\"(\\d+)\"");
  for (auto it = std::sregex_iterator(dom.begin(), dom.end(), li); it != std::sregex_iterator();
       ++it)
    out[unescape_html((*it)[1])] = {(*it)[2], std::stoi((*it)[3]), std::stoi((*it)[4]),
                                    std::stoi((*it)[5])};
  return out;
}

// What the trace says at time t: each node's last status and its SUCCESS /
// FAILURE transitions so far.
struct TraceNode {
  std::string status = "IDLE";
  int successes = 0, failures = 0;
};
std::map<std::string, TraceNode> trace_at(const fs::path& trace, double t) {
  std::map<std::string, TraceNode> out;
  std::ifstream in(trace);
  std::string line;
  while (std::getline(in, line)) {
    const json e = json::parse(line);
    TraceNode& n = out[e["node"].get<std::string>()];
    if (e["t"].get<double>() > t) continue;
    n.status = e["status"].get<std::string>();
    n.successes += n.status == "SUCCESS";
    n.failures += n.status == "FAILURE";
  }
  return out;
}

std::vector<std::vector<std::string>> csv_rows(const fs::path& p) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(p);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) f.push_back(cell);
    if (!line.empty() && line.back() == ',') f.emplace_back();
    rows.push_back(f);
  }
  return rows;
}

// A screenshot is blank when its scene area is one flat colour.
double scene_contrast(const fs::path& png) {
  const cv::Mat img = cv::imread(png.string(), cv::IMREAD_GRAYSCALE);
  if (img.empty()) return 0;
  cv::Scalar mean, sd;
  cv::meanStdDev(img(cv::Rect(20, 100, std::min(700, img.cols - 40), 380)), mean, sd);
  return sd[0];
}

class ReplayPage : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (chromium().empty()) return;
    run_dir_ = new fs::path(scratch_path("replay", "run"));
    const std::string args = "run '" + (kSource / "missions/dock.yaml").string() +
                             "' --scenario '" +
                             (kSource / "missions/scenarios/table1.yaml").string() +
                             "#C-1 near' --seed 1 --out '" + run_dir_->string() + "'";
    run_rc_ = run_dock6d(args, run_dir_->parent_path() / "run.log");
  }
  static void TearDownTestSuite() { delete run_dir_; }
  void SetUp() override {
    if (chromium().empty())
      GTEST_SKIP() << "chromium is not installed (tools/bootstrap installs it)";
    ASSERT_EQ(run_rc_, 0) << read_text(run_dir_->parent_path() / "run.log");
  }
  static fs::path* run_dir_;
  static int run_rc_;
};
fs::path* ReplayPage::run_dir_ = nullptr;
int ReplayPage::run_rc_ = -1;

TEST_F(ReplayPage, ShowsTheTraceAndTheArmAtTheScrubbedTime) {
  const fs::path log = run_dir_->parent_path() / "view.log";
  ASSERT_EQ(run_dock6d("view '" + run_dir_->string() + "'", log), 0) << read_text(log);
  const fs::path page = *run_dir_ / "replay.html";
  EXPECT_EQ(read_text(log), page.string() + "\n");
  ASSERT_TRUE(fs::exists(*run_dir_ / "three.min.js"));

  // T: 0.5 s into the approach, when the arm moves and nodes are running.
  double t_exec = -1;
  std::string exec_path;
  {
    std::ifstream in(*run_dir_ / "trace.jsonl");
    std::string line;
    while (std::getline(in, line)) {
      const json e = json::parse(line);
      const std::string node = e["node"];
      if (t_exec < 0 && e["status"] == "RUNNING" && node.find("/execute[") != std::string::npos) {
        t_exec = e["t"].get<double>();
        exec_path = node;
      }
    }
  }
  ASSERT_GT(t_exec, 0) << "the run never executed a path";
  const double t = t_exec + 0.5013;

  const fs::path dom_file = run_dir_->parent_path() / "replay_dom.html";
  const fs::path chrome_log = run_dir_->parent_path() / "chromium.log";
  const std::string url = "file://" + page.string() + "#t=" + std::to_string(t);
  ASSERT_EQ(run_chromium(url, run_dir_->parent_path() / "profile", chrome_log, dom_file), 0)
      << read_text(chrome_log);
  const std::string dom = read_text(dom_file);
  ASSERT_NE(dom.find("data-ready=\"1\""), std::string::npos) << "the page did not finish: " << dom;
  EXPECT_EQ(pre_text(dom, "console-errors"), "");
  EXPECT_EQ(read_text(chrome_log).find("Uncaught"), std::string::npos) << read_text(chrome_log);

  // The tree panel at T is the trace at T.
  const auto shown = tree_panel(dom);
  const auto truth = trace_at(*run_dir_ / "trace.jsonl", t);
  ASSERT_FALSE(truth.empty());
  int running = 0, succeeded = 0;
  for (const auto& [path, n] : truth) {
    ASSERT_TRUE(shown.count(path)) << path << " is not in the tree panel";
    const ShownNode& s = shown.at(path);
    EXPECT_EQ(s.status, n.status) << path;
    EXPECT_EQ(s.successes, n.successes) << path;
    EXPECT_EQ(s.failures, n.failures) << path;
    EXPECT_GE(s.ticks, s.successes + s.failures) << path;
    running += n.status == "RUNNING";
    succeeded += n.status == "SUCCESS";
  }
  EXPECT_EQ(shown.at(exec_path).status, "RUNNING");
  // Every node of the mission (tree.txt) is in the panel, with its parameters.
  std::size_t tree_lines = 0;
  {
    std::ifstream in(*run_dir_ / "tree.txt");
    std::string line;
    while (std::getline(in, line)) tree_lines += !line.empty();
  }
  EXPECT_EQ(shown.size(), tree_lines);
  EXPECT_NE(dom.find("<span class=\"params\"> attempts=3</span>"), std::string::npos) << dom;
  EXPECT_GE(running, 3);
  EXPECT_GE(succeeded, 3);

  // The end dock in the scene is FK of telemetry's joint angles at T.
  const json state = json::parse(pre_text(dom, "scene-state"));
  EXPECT_NEAR(state["t"].get<double>(), t, 1e-6);
  EXPECT_TRUE(state["drawn"].get<bool>()) << "no WebGL: the scene was not drawn";
  const auto rows = csv_rows(*run_dir_ / "telemetry.csv");
  const std::size_t row = state["row"].get<std::size_t>() + 1;  // past the header
  ASSERT_LT(row, rows.size());
  EXPECT_LE(std::stod(rows[row][0]), t);
  if (row + 1 < rows.size()) {
    EXPECT_GT(std::stod(rows[row + 1][0]), t);
  }
  const auto world =
      world::sim::load_world_options((kSource / "missions/worlds/default.yaml").string());
  const world::kinematics::ChainKinematics kin(world.arm.chain);
  Eigen::VectorXd q(kin.dof());
  for (int i = 0; i < kin.dof(); ++i) q[i] = std::stod(rows[row][3 + static_cast<std::size_t>(i)]);
  EXPECT_GT(q.norm(), 0.1) << "the arm should be out of its rest pose at T";
  const double rig = std::stod(rows[row][1]);
  const Eigen::Isometry3d base =
      Eigen::Isometry3d(Eigen::AngleAxisd(rig, Eigen::Vector3d::UnitZ())) *
      Eigen::Translation3d(world.bar.half_length_m, 0, world.pivot.height_m);
  const Eigen::Vector3d expected = (base * kin.end_dock(q)).translation();
  const Eigen::Vector3d drawn(state["end_dock_m"][0].get<double>(),
                              state["end_dock_m"][1].get<double>(),
                              state["end_dock_m"][2].get<double>());
  EXPECT_LT((drawn - expected).norm(), 1e-3)
      << "scene " << drawn.transpose() << " FK " << expected.transpose();

  // The located dock offset (the last locate's target seen from the end
  // dock) is plotted beside the true one, and at T they agree to within the
  // locate's error: a few millimetres, not the offset itself.
  EXPECT_NE(dom.find("located x"), std::string::npos) << "no located series in the plots";
  ASSERT_TRUE(state["located_offset_mm"].is_array()) << state.dump();
  const Eigen::Vector3d located(state["located_offset_mm"][0].get<double>(),
                                state["located_offset_mm"][1].get<double>(),
                                state["located_offset_mm"][2].get<double>());
  const std::vector<std::string>& header = rows[0];
  const auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    return std::stod(rows[row].at(static_cast<std::size_t>(it - header.begin())));
  };
  const Eigen::Vector3d true_offset(column("dock_offset_x_mm"), column("dock_offset_y_mm"),
                                    column("dock_offset_z_mm"));
  EXPECT_GT(true_offset.norm(), 20.0) << "the arm should still be on its way at T";
  EXPECT_LT((located - true_offset).norm(), 8.0)
      << "located " << located.transpose() << " true " << true_offset.transpose();

  // Not blank.
  const fs::path png = run_dir_->parent_path() / "replay.png";
  ASSERT_EQ(run_chromium(url, run_dir_->parent_path() / "profile", chrome_log, {}, png), 0);
  EXPECT_GT(scene_contrast(png), 8.0);
}

// `cmake --install` into a prefix, then the installed dock6d writes the
// replay with the source tree hidden (a tmpfs mounted over it in a user and
// mount namespace): the page files are built in, the world and scenario
// defaults come from <prefix>/share/dock6d.
TEST_F(ReplayPage, AnInstalledDock6dNeedsNoSourceTree) {
  const fs::path prefix = scratch_path("replay", "prefix");
  const fs::path build = fs::path(DOCK6D_BINARY).parent_path();
  const fs::path log = run_dir_->parent_path() / "install.log";
  ASSERT_EQ(std::system(("cmake --install '" + build.string() + "' --prefix '" + prefix.string() +
                         "' > '" + log.string() + "' 2>&1")
                            .c_str()),
            0)
      << read_text(log);
  const std::string hide = "unshare -r -m sh -c 'mount -t tmpfs none \"" + kSource.string() +
                           "\" && test ! -e \"" + (kSource / "CMakeLists.txt").string() + "\" && ";
  if (std::system((hide + "true' > /dev/null 2>&1").c_str()) != 0)
    GTEST_SKIP() << "no user and mount namespaces here (unshare -r -m) to hide the source tree";
  const fs::path run = scratch_path("replay", "installed_run");
  fs::copy(*run_dir_, run, fs::copy_options::recursive);
  fs::remove(run / "replay.html");
  const fs::path view_log = run_dir_->parent_path() / "installed_view.log";
  const int rc =
      std::system((hide + "exec \"" + (prefix / "bin" / "dock6d").string() + "\" view \"" +
                   run.string() + "\"' > '" + view_log.string() + "' 2>&1")
                      .c_str());
  ASSERT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 0) << read_text(view_log);
  EXPECT_EQ(read_text(view_log), (run / "replay.html").string() + "\n");
  const std::string page = read_text(run / "replay.html");
  EXPECT_NE(page.find(read_text(kSource / "app/replay/web/replay.js")), std::string::npos)
      << "the page's script is not the built-in replay.js";
  EXPECT_NE(page.find(read_text(kSource / "app/replay/web/replay.css")), std::string::npos);
  for (const char* key :
       {"{{HEAD}}", "{{TITLE}}", "{{CSS}}", "{{ASSETS}}", "{{DATA}}", "{{SCRIPT}}"})
    EXPECT_EQ(page.find(key), std::string::npos) << key << " was left in the page";
  EXPECT_NE(page.find((prefix / "share/dock6d/missions/worlds/default.yaml").string()),
            std::string::npos)
      << "the world should be the installed default";
  EXPECT_TRUE(fs::exists(run / "three.min.js"));
}

TEST_F(ReplayPage, BatchIndexLinksEveryRunToItsReplay) {
  // A batch folder of two runs: the real run, and the same run as a failure.
  const fs::path batch = scratch_path("replay", "batch");
  RunSummary ok = read_summary_json((*run_dir_ / "summary.json").string());
  RunSummary bad = ok;
  bad.seed = ok.seed + 1;
  bad.status = "failure";
  bad.failure_reason = "timeout";
  fs::create_directories(batch / "runs");
  for (const RunSummary& s : {ok, bad})
    fs::copy(*run_dir_, batch / "runs" / run_dir_name(s.scenario, s.seed),
             fs::copy_options::recursive);
  write_results_csv((batch / "results.csv").string(), {ok, bad});

  const fs::path log = batch.parent_path() / "view_batch.log";
  ASSERT_EQ(run_dock6d("view '" + batch.string() + "'", log), 0) << read_text(log);
  const fs::path index = batch / "index.html";
  EXPECT_EQ(read_text(log), index.string() + "\n");
  for (const RunSummary& s : {ok, bad})
    EXPECT_TRUE(fs::exists(batch / "runs" / run_dir_name(s.scenario, s.seed) / "replay.html"));

  const fs::path dom_file = batch.parent_path() / "index_dom.html";
  const fs::path chrome_log = batch.parent_path() / "chromium_batch.log";
  ASSERT_EQ(run_chromium("file://" + index.string(), batch.parent_path() / "profile_b", chrome_log,
                         dom_file),
            0);
  const std::string dom = read_text(dom_file);
  ASSERT_NE(dom.find("data-ready=\"1\""), std::string::npos) << dom;
  EXPECT_EQ(pre_text(dom, "console-errors"), "");
  EXPECT_NE(dom.find("data-category=\"C-1\" data-successes=\"1\" data-runs=\"2\""),
            std::string::npos);
  EXPECT_NE(dom.find("<td>timeout</td>"), std::string::npos);
  const std::size_t table = dom.find("<table id=\"runs\"");
  ASSERT_NE(table, std::string::npos);
  const std::string runs = dom.substr(table, dom.find("</table>", table) - table);
  const std::regex link("<a class=\"replay\" href=\"([^\"]+)\"");
  std::vector<std::string> links;
  for (auto it = std::sregex_iterator(runs.begin(), runs.end(), link); it != std::sregex_iterator();
       ++it)
    links.push_back((*it)[1]);
  ASSERT_EQ(links.size(), 2u);
  for (const auto& l : links) EXPECT_TRUE(fs::exists(batch / l)) << l;

  // A run page of the batch loads its three.js from the batch folder.
  const fs::path run_page = batch / links[1];
  const fs::path run_dom = batch.parent_path() / "batch_run_dom.html";
  ASSERT_EQ(run_chromium("file://" + run_page.string() + "#t=5", batch.parent_path() / "profile_b",
                         chrome_log, run_dom),
            0);
  const std::string rd = read_text(run_dom);
  EXPECT_NE(rd.find("data-ready=\"1\""), std::string::npos);
  EXPECT_EQ(pre_text(rd, "console-errors"), "");
  EXPECT_TRUE(json::parse(pre_text(rd, "scene-state"))["drawn"].get<bool>());

  const fs::path png = batch.parent_path() / "index.png";
  ASSERT_EQ(run_chromium("file://" + index.string(), batch.parent_path() / "profile_b", chrome_log,
                         {}, png),
            0);
  const cv::Mat img = cv::imread(png.string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(img.empty());
  cv::Scalar mean, sd;
  cv::meanStdDev(img, mean, sd);
  EXPECT_GT(sd[0], 5.0);
}

TEST(Replay, AFolderThatIsNotARunIsBadInput) {
  const fs::path empty = scratch_path("replay_bad", "empty");
  fs::create_directories(empty);
  const fs::path log = empty.parent_path() / "log";
  EXPECT_EQ(run_dock6d("view '" + empty.string() + "'", log), 2);
  EXPECT_NE(read_text(log).find("neither a run"), std::string::npos) << read_text(log);
}

TEST(Replay, AMalformedTraceNamesItsLine) {
  const fs::path run = scratch_path("replay_bad", "run");
  fs::create_directories(run);
  std::ofstream(run / "telemetry.csv") << "t_s,rig_angle_rad,wheel_speed_rad_s,q0_rad\n0,0,0,0\n";
  std::ofstream(run / "trace.jsonl")
      << "{\"t\":0,\"node\":\"/a\",\"status\":\"RUNNING\"}\nnot json\n";
  ReplayOptions o;
  try {
    write_run_replay(run.string(), o);
    FAIL() << "no error";
  } catch (const ReplayError& e) {
    EXPECT_NE(std::string(e.what()).find("trace.jsonl:2:1"), std::string::npos) << e.what();
  }
}

// One HTTP request to 127.0.0.1:port; the whole answer ("" if no connection).
std::string http_get(int port, const std::string& request) {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(s, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(s);
    return "";
  }
  ::send(s, request.data(), request.size(), 0);
  std::string answer;
  char buf[4096];
  for (ssize_t n; (n = ::recv(s, buf, sizeof buf, 0)) > 0;) answer.append(buf, n);
  ::close(s);
  return answer;
}

TEST(Replay, ServesTheFolderOnLoopbackOnly) {
  const fs::path run = scratch_path("replay_serve", "run");
  fs::create_directories(run);
  std::ofstream(run / "telemetry.csv") << "t_s,rig_angle_rad,wheel_speed_rad_s,q0_rad\n0,0,0,0\n";
  const int port = 20000 + getpid() % 20000;
  const pid_t child = fork();
  if (child == 0) {
    const std::string p = std::to_string(port);
    freopen("/dev/null", "w", stdout);
    execl(DOCK6D_BINARY, DOCK6D_BINARY, "view", run.c_str(), "--serve", p.c_str(), nullptr);
    _exit(127);
  }
  std::string page;
  for (int i = 0; i < 100 && page.empty(); ++i) {
    usleep(100000);
    page = http_get(port, "GET /replay.html#t=3 HTTP/1.1\r\nHost: x\r\n\r\n");
  }
  EXPECT_EQ(page.rfind("HTTP/1.1 200 OK", 0), 0u) << page.substr(0, 200);
  EXPECT_NE(page.find("<title>dock6d replay"), std::string::npos);
  EXPECT_EQ(http_get(port, "GET /../../etc/passwd HTTP/1.1\r\n\r\n").rfind("HTTP/1.1 404", 0), 0u);
  const std::string part =
      http_get(port, "GET /telemetry.csv HTTP/1.1\r\nRange: bytes=4-6\r\n\r\n");
  EXPECT_EQ(part.rfind("HTTP/1.1 206", 0), 0u) << part;
  EXPECT_EQ(part.substr(part.size() - 3), "rig");
  kill(child, SIGTERM);
  int status = 0;
  waitpid(child, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
}

}  // namespace
}  // namespace dock6d::tools
