// plan_dock: Algorithm 2 and the path that follows it as a node: the dock
// poses by a named IK solver and the path to them
// (skills/docking/dock_path.hpp), from the located target and the encoders.
#include <fmt/format.h>

#include <cmath>
#include <sstream>

#include "skills/docking/dock_path.hpp"
#include "skills/nodes/all_nodes.hpp"
#include "skills/nodes/blackboard_types.hpp"
#include "skills/nodes/robot_action.hpp"
#include "skills/plan/ik_solver.hpp"

namespace dock6d::skills::nodes {
namespace {

// "particles=200, iterations=100" -> {particles: 200, iterations: 100}.
plan::IkParams parse_solver_params(const std::string& text) {
  plan::IkParams params;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto eq = item.find('=');
    if (eq == std::string::npos) {
      if (item.find_first_not_of(" \t") == std::string::npos) continue;
      throw exec::BuildError("solver_params entry '" + item +
                             "' has no '=' (expected name=value, ...)");
    }
    auto trim = [](std::string s) {
      s.erase(0, s.find_first_not_of(" \t"));
      s.erase(s.find_last_not_of(" \t") + 1);
      return s;
    };
    const std::string key = trim(item.substr(0, eq));
    try {
      params[key] = std::stod(trim(item.substr(eq + 1)));
    } catch (const std::exception&) {
      throw exec::BuildError("solver_params value of '" + key +
                             "' is not a number (expected name=value, ...)");
    }
  }
  return params;
}

class PlanDock final : public exec::SyncActionNode {
 public:
  // What a mission sets (the meanings are in declaration()): the solver,
  // and the planner's options (path.tilt_step_rad from tilt_step_deg).
  struct Options {
    std::string solver = "fast";
    std::string solver_params;
    docking::DockPathOptions path;
    double tilt_step_deg = docking::DockPathOptions{}.tilt_step_rad * 180 / M_PI;
  };

  // The node type: its parameters, with Options{} as their defaults, their
  // ranges and meanings.
  static Declaration<PlanDock> declare() {
    using O = Options;
    using docking::DockPathOptions;
    return Declaration<PlanDock>("plan_dock",
                                 "Pre-dock and dock poses and a path to them (IK solver by name; "
                                 "pso_paper is the paper's 1000 x 500 PSO)")
        .input<Pose>("target", "the target dock pose (arm-base frame)")
        .output<DockPath>("out", "the path")
        .param("solver", &O::solver, "IK solver for the dock poses: fast, pso or pso_paper")
        .param("solver_params", &O::solver_params,
               "solver parameters, e.g. \"particles=200, iterations=100\"")
        .param("standoff_m", member(&O::path, &DockPathOptions::standoff_m),
               "pre-dock distance out along the dock axis", above(0))
        .param("hover_m", member(&O::path, &DockPathOptions::hover_m),
               "the transit comes down the dock axis from this far out", above(0))
        .param("approach_step_m", member(&O::path, &DockPathOptions::approach_step_m),
               "waypoint spacing of the approach", above(0))
        .param("overtravel_m", member(&O::path, &DockPathOptions::overtravel_m),
               "the approach ends this far past the mating pose", at_least(0))
        .param("max_position_error_m", member(&O::path, &DockPathOptions::max_position_error_m),
               "largest IK residual accepted at the dock pose", above(0))
        .param("twists", member(&O::path, &DockPathOptions::twists),
               "dock symmetry: turns about the axis tried", at_least(1))
        .param("min_face_clearance_m", member(&O::path, &DockPathOptions::min_face_clearance_m),
               "the last module's bodies stay this far behind the end-dock face on the approach "
               "(negative: a rough plan that may touch, e.g. only to choose where to look from)")
        .param("tilt_steps", member(&O::path, &DockPathOptions::tilt_steps),
               "when the located axis cannot be followed, try axes tilted by 1..tilt_steps "
               "steps (eight directions each; 0: the located axis only)",
               at_least(0))
        .param("tilt_step_deg", &O::tilt_step_deg,
               "tilt step (keep tilt_steps x step inside the dock's angular capture envelope)",
               above(0))
        .param("transit_clear_m", member(&O::path, &DockPathOptions::transit_clear_radius_m),
               "the transit keeps the end dock's centre this far from the target's axis wherever "
               "it is lower than the pre-dock pose (the end module beside the target module)",
               above(0))
        .param("lift_check_m", member(&O::path, &DockPathOptions::lift_check_m),
               "prefer dock configurations the docked pair can be lifted this far from with "
               "the proximal joints (0: no check)",
               at_least(0))
        .returns({codes::kIkUnreachable});
  }

  PlanDock(exec::NodeArgs& a, SkillContext& ctx, const Options& o)
      : SyncActionNode(a),
        ctx_(ctx),
        target_(a.input<Pose>("target")),
        out_(a.output<DockPath>("out")),
        solver_(o.solver),
        params_(parse_solver_params(o.solver_params)),
        options_(o.path) {
    bool known = false;
    for (const auto& n : plan::ik_solver_names()) known = known || n == solver_;
    if (!known) {
      std::string names;
      for (const auto& n : plan::ik_solver_names()) names += (names.empty() ? "" : ", ") + n;
      throw exec::BuildError("unknown IK solver '" + solver_ + "' (expected one of: " + names +
                             ")");
    }
    options_.tilt_step_rad = o.tilt_step_deg * M_PI / 180;
  }

 private:
  Status run() override {
    world::Robot& robot = ctx_.robot();
    const world::kinematics::ChainKinematics& kin = kin_.get(robot.chain());
    std::unique_ptr<plan::IkSolver> solver, tracker;
    try {
      solver = plan::make_ik_solver(solver_, kin, params_);
      tracker = docking::make_tracking_solver(kin);
    } catch (const std::invalid_argument& e) {
      return fail(codes::kIkUnreachable, e.what());
    }
    std::string why;
    auto path = docking::plan_dock_path(kin, robot.chain(), *solver, *tracker, target_.get(),
                                        robot.joint_positions(), options_, &why);
    if (!path) return fail(codes::kIkUnreachable, why);
    context().log(
        "info", *this,
        fmt::format(
            "path: {} transit + {} approach waypoints ({}), dock residual {:.3f} mm{}{}",
            path->transit.size(), path->approach.size(), solver_,
            path->dock_position_error_m * 1000,
            path->axis_tilt_rad > 0
                ? fmt::format(", along an axis tilted {:.1f} deg from the located one",
                              path->axis_tilt_rad * 180 / M_PI)
                : std::string(),
            path->liftable ? "" : "; no workable dock configuration leaves a proximal lift"));
    out_.set(std::move(*path));
    return Status::kSuccess;
  }

  SkillContext& ctx_;
  exec::Input<Pose> target_;
  exec::Output<DockPath> out_;
  std::string solver_;
  plan::IkParams params_;
  docking::DockPathOptions options_;
  KinematicsCache kin_;
};

}  // namespace

const NodeDeclaration& plan_dock_node() { return declaration_of<PlanDock>(); }

}  // namespace dock6d::skills::nodes
