// `dock6d phases DIR... [--status S]...`: where the runs' time went, the
// mean simulated seconds per leaf node type by scenario row, as a Markdown
// table (app/phases.hpp).
#include "app/phases.hpp"

#include <memory>

#include "tools/cli/command.hpp"

namespace {

struct PhasesArgs {
  std::vector<std::string> dirs;
  std::vector<std::string> statuses;
};

const dock6d::cli::Command phases_cmd{
    "phases",
    "Where the time went: mean simulated seconds per node type by row, from batch or run folders",
    [](CLI::App& sub) {
      auto a = std::make_shared<PhasesArgs>();
      sub.add_option("dirs", a->dirs, "Batch folders (results.jsonl) or run folders (summary.json)")
          ->required();
      sub.add_option("--status", a->statuses,
                     "Count only runs of this status (success, failure, error; repeatable)");
      return [a] { return dock6d::tools::phases_main(a->dirs, a->statuses); };
    }};

}  // namespace
