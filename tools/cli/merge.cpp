// `dock6d merge DIR... --out DIR`: joins the folders of the shards of one
// batch (`dock6d batch ... --shard K/N`) into one results.csv, results.jsonl
// and summary.md, as the batch run whole would have written them
// (app/batch.hpp merge_main).
#include <memory>

#include "app/batch.hpp"
#include "tools/cli/command.hpp"

namespace {

struct MergeArgs {
  std::vector<std::string> dirs;
  std::string out;
};

const dock6d::cli::Command merge_cmd{
    "merge",
    "Join the shard folders of one batch (batch --shard K/N) into one results.csv and summary.md",
    [](CLI::App& sub) {
      auto a = std::make_shared<MergeArgs>();
      sub.add_option("dirs", a->dirs, "The shards' --out folders, every shard of the batch once")
          ->required();
      sub.add_option("--out", a->out, "Output folder of the merged batch")->required();
      return [a] { return dock6d::tools::merge_main(a->dirs, a->out); };
    }};

}  // namespace
