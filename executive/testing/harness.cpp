// Scripted stand-ins and the mission harness (see harness.hpp).
#include "executive/testing/harness.hpp"

#include <fmt/format.h>

#include <optional>
#include <sstream>
#include <stdexcept>

namespace dock6d::exec::testing {

std::vector<ScriptStep> parse_script(const std::string& text) {
  std::vector<ScriptStep> steps;
  std::stringstream all(text);
  std::string part;
  while (std::getline(all, part, ',')) {
    std::istringstream words(part);
    std::string status;
    if (!(words >> status)) throw std::invalid_argument("empty step in script '" + text + "'");
    ScriptStep step;
    const std::optional<Status> named = status_from_string(status);
    if (!named || *named == Status::kIdle)
      throw std::invalid_argument("step '" + part +
                                  "': status must be RUNNING, SUCCESS or FAILURE");
    step.status = *named;
    std::string word;
    if (words >> word) {
      if (word.size() > 1 && word[0] == 'x' && std::isdigit(static_cast<unsigned char>(word[1]))) {
        step.repeat = std::stoi(word.substr(1));
        if (step.repeat < 1) throw std::invalid_argument("step '" + part + "': xN needs N >= 1");
        word.clear();
        words >> word;
      }
      if (!word.empty()) {
        if (step.status != Status::kFailure)
          throw std::invalid_argument("step '" + part + "': only FAILURE takes a code");
        step.code = word;
        std::string rest;
        std::getline(words, rest);
        if (auto b = rest.find_first_not_of(' '); b != std::string::npos)
          step.message = rest.substr(b);
      }
    }
    if (step.status == Status::kFailure && step.code.empty()) step.code = "scripted_failure";
    if (step.status == Status::kFailure && step.message.empty()) step.message = "scripted";
    steps.push_back(std::move(step));
  }
  if (steps.empty()) throw std::invalid_argument("empty script");
  return steps;
}

namespace {

class StandIn final : public Node {
 public:
  StandIn(NodeArgs& a, std::vector<ScriptStep> steps, bool may_run, StandInStats* by_type,
          StandInStats* by_path)
      : Node(a),
        steps_(std::move(steps)),
        may_run_(may_run),
        by_type_(by_type),
        by_path_(by_path) {}
  // As the replaced type's kind says, so that the loader's checks see the real mission.
  bool may_run() const override { return may_run_; }

 private:
  Status on_tick() override {
    const bool start = status() != Status::kRunning;
    for (StandInStats* s : {by_type_, by_path_}) {
      ++s->ticks;
      if (start) ++s->starts;
    }
    const ScriptStep& step = steps_[index_];
    if (++used_ >= step.repeat && index_ + 1 < steps_.size()) {
      ++index_;
      used_ = 0;
    }
    if (step.status == Status::kFailure) return fail(step.code, step.message);
    return step.status;
  }
  void on_halt() override {
    ++by_type_->halts;
    ++by_path_->halts;
  }
  std::vector<ScriptStep> steps_;
  bool may_run_;
  std::size_t index_ = 0;
  int used_ = 0;
  StandInStats* by_type_;
  StandInStats* by_path_;
};

}  // namespace

MissionHarness::MissionHarness(Registration register_nodes) { register_nodes(registry_); }
MissionHarness::~MissionHarness() = default;

void MissionHarness::install(const std::string& type) {
  if (!registry_.find(type)) throw std::invalid_argument("no node type '" + type + "' to script");
  const bool may_run = registry_.find(type)->kind() != NodeKind::kCondition;
  registry_.replace_factory(type, [this, type, may_run](NodeArgs& a) -> std::unique_ptr<Node> {
    std::vector<ScriptStep> steps = {ScriptStep{}};
    if (auto p = by_path_.find(a.path); p != by_path_.end())
      steps = p->second;
    else if (auto t = by_type_.find(type); t != by_type_.end())
      steps = t->second;
    // std::map nodes are stable: the pointers outlive the tree.
    return std::make_unique<StandIn>(a, std::move(steps), may_run, &stats_[type], &stats_[a.path]);
  });
}

MissionHarness& MissionHarness::script(const std::string& type, const std::string& script) {
  by_type_[type] = parse_script(script);
  install(type);
  return *this;
}

MissionHarness& MissionHarness::script_path(const std::string& type, const std::string& path,
                                            const std::string& script) {
  by_path_[path] = parse_script(script);
  install(type);
  return *this;
}

RunResult MissionHarness::run_file(const std::string& path) {
  reset();
  return run(load_mission_file(path, registry_));
}

RunResult MissionHarness::run_text(const std::string& yaml, const std::string& file) {
  reset();
  return run(load_mission_text(yaml, file, registry_));
}

void MissionHarness::reset() {
  // The old tree's stand-ins point into stats_: drop the tree first.
  tree_.reset();
  recorder_.clear();
  stats_.clear();
}

RunResult MissionHarness::run(LoadResult loaded) {
  if (!loaded.ok()) throw std::runtime_error("mission does not load:\n" + loaded.report());
  tree_ = std::move(loaded.tree);
  tree_->context().add_sink(&recorder_);
  tree_->context().set_log([](std::string_view, const Node&, std::string_view) {});
  return run_simulated(*tree_);
}

StandInStats MissionHarness::stats(const std::string& type_or_path) const {
  auto it = stats_.find(type_or_path);
  return it == stats_.end() ? StandInStats{} : it->second;
}

}  // namespace dock6d::exec::testing
