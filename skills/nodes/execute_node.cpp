// execute: follows a dock path's transit to the pre-dock pose (the path
// from plan_dock), over the Robot interface: encoders and joint commands.
#include <fmt/format.h>

#include "skills/nodes/all_nodes.hpp"
#include "skills/nodes/arm_move_params.hpp"
#include "skills/nodes/blackboard_types.hpp"
#include "skills/nodes/robot_action.hpp"

namespace dock6d::skills::nodes {
namespace {

// What a mission sets (the meanings are in Execute::declare()).
struct ExecuteOptions : ArmOptions {
  ArmMove move;
};

class Execute final : public ArmNode<ExecuteOptions> {
 public:
  // The node type: its parameters, with Options{} as their defaults, their
  // ranges and meanings.
  static Declaration<Execute> declare() {
    return Declaration<Execute>("execute",
                                "Follows the path's transit to the pre-dock pose (halted: the arm "
                                "holds where it is)")
        .input<DockPath>("path", "the path from plan_dock")
        .with(arm_move<ExecuteOptions>(&ExecuteOptions::move,
                                       "joint speed (largest joint), smooth starts and stops"))
        .param("balance_wheel", &ExecuteOptions::balance_wheel, kBalanceWheelDoc)
        .returns({codes::kIkUnreachable, codes::kTimeout, codes::kArmStalled});
  }

  Execute(exec::NodeArgs& a, SkillContext& ctx, const Options& o)
      : ArmNode(a, ctx, o), path_(a.input<DockPath>("path")) {}

 private:
  Status start() override {
    const DockPath& p = path_.get();
    if (p.dof != ctx_.robot().chain().dof())
      return fail(codes::kIkUnreachable, fmt::format("the path is for {} joints, the arm has {}",
                                                     p.dof, ctx_.robot().chain().dof()));
    follower_.start(p.transit, o_.move.follower(), ctx_.robot().now());
    return on_running();
  }
  Status running() override {
    const Status s = follow([this] {
      return fmt::format("no progress at waypoint {} of {} ({:.3f} rad off)", follower_.index() + 1,
                         follower_.size(), follower_.error_rad());
    });
    if (s != Status::kRunning) return s;
    if (elapsed() > o_.move.timeout_s) return fail(codes::kTimeout, "the transit took too long");
    return Status::kRunning;
  }
  void on_halted() override { follower_.hold(ctx_.robot()); }

  exec::Input<DockPath> path_;
};

}  // namespace

const NodeDeclaration& execute_node() { return declaration_of<Execute>(); }

}  // namespace dock6d::skills::nodes
