// select_target: in a world of several target modules (each with its own
// tag), makes the module with tag `tag_id` the one the skills look for from
// now on: locate, center and target_in_view read that tag (the data sheet of
// the module is the same). The search for the green marker finds any
// module's marker; the tag says which module it is.
#include <fmt/format.h>

#include "skills/nodes/all_nodes.hpp"
#include "skills/nodes/robot_action.hpp"

namespace dock6d::skills::nodes {
namespace {

using exec::Status;

class SelectTarget final : public exec::SyncActionNode {
 public:
  // What a mission sets (the meanings are in declare()).
  struct Options {
    int tag_id = 0;
  };

  static Declaration<SelectTarget> declare() {
    using O = Options;
    return Declaration<SelectTarget>("select_target",
                                     "Makes the module with this tag the target the skills look "
                                     "for from now on (a world with several target modules)")
        .param("tag_id", &O::tag_id, "the target module's tag36h11 id", at_least(0));
  }

  SelectTarget(exec::NodeArgs& a, SkillContext& ctx, const Options& o)
      : SyncActionNode(a), ctx_(ctx), o_(o) {
    if (o.tag_id > 586)
      throw exec::BuildError(
          fmt::format("tag_id is {} (expected a tag36h11 id, 0 to 586)", o.tag_id));
  }

 private:
  Status run() override {
    ctx_.select_target(o_.tag_id);
    context().log("info", *this, fmt::format("the target is the module with tag {}", o_.tag_id));
    return Status::kSuccess;
  }

  SkillContext& ctx_;
  const Options o_;
};

}  // namespace

const NodeDeclaration& select_target_node() { return declaration_of<SelectTarget>(); }

}  // namespace dock6d::skills::nodes
