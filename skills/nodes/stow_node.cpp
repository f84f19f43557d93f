// stow: returns the arm to its search pose (the joints at the start of the
// run), back along the last dock path when the arm is on it, over the Robot
// interface: encoders and joint commands.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "skills/docking/dock_path.hpp"
#include "skills/nodes/all_nodes.hpp"
#include "skills/nodes/blackboard_types.hpp"
#include "skills/nodes/robot_action.hpp"

namespace dock6d::skills::nodes {
namespace {

// What a mission sets (the meanings are in Stow::declare()).
struct StowOptions : ArmOptions {
  double speed_rad_s = 0.6;
  double raise_m = 0.05;
};

class Stow final : public ArmNode<StowOptions> {
 public:
  // The node type: its parameters, with Options{} as their defaults, their
  // ranges and meanings.
  static Declaration<Stow> declare() {
    return Declaration<Stow>(
               "stow",
               "Returns the arm to its search pose (the joints at the start): back along the last "
               "dock path when given and the arm is on it, otherwise straight up first")
        .param("speed_rad_s", &StowOptions::speed_rad_s, "joint speed", above(0))
        .param("raise_m", &StowOptions::raise_m, "first move the end dock up this much",
               at_least(0))
        .input<DockPath>(
            "path",
            "the last dock path (e.g. \"{path}\"): when the arm is on it, back out along it "
            "the way it came, then home (the first attempt has none yet)")
        .optional()
        .param("balance_wheel", &StowOptions::balance_wheel, kBalanceWheelDoc)
        .returns({codes::kArmStalled});
  }

  Stow(exec::NodeArgs& a, SkillContext& ctx, const Options& o) : ArmNode(a, ctx, o) {
    if (a.has("path")) path_ = a.input<DockPath>("path");
  }

 private:
  Status start() override {
    world::Robot& robot = ctx_.robot();
    const Eigen::VectorXd& home = ctx_.start_joints();
    const Eigen::VectorXd q = robot.joint_positions();
    if (home.size() != q.size())
      return Status::kSuccess;  // the arm has grown: nothing to return to
    if ((home - q).cwiseAbs().maxCoeff() < 0.02) return Status::kSuccess;
    std::vector<Eigen::VectorXd> waypoints;
    if (retrace(q, home, waypoints)) {
      follower_.start(std::move(waypoints), {.speed_rad_s = o_.speed_rad_s, .lag_tol_rad = 0.05},
                      robot.now());
      return on_running();
    }
    // Straight up first, clear of the target, then joint space home.
    const ChainKinematics& kin = kin_.get(robot.chain());
    Pose up = kin.end_dock(q);
    up.translation().z() += o_.raise_m;
    Eigen::VectorXd qq = q;
    auto tracker = docking::make_tracking_solver(kin);
    std::string why;
    if (!docking::cartesian_segment(*tracker, kin.end_dock(q), up, 6, qq, waypoints, 0.01, 0.1, 0.5,
                                    &why)) {
      waypoints.clear();
      qq = q;
    }
    append_joint_line(qq, home, 2, waypoints);
    follower_.start(std::move(waypoints), {.speed_rad_s = o_.speed_rad_s, .lag_tol_rad = 0.05},
                    robot.now());
    return on_running();
  }
  Status running() override {
    return follow([] { return "the arm could not return to its search pose"; });
  }
  void on_halted() override { follower_.hold(ctx_.robot()); }

  // A straight joint-space line from `from` (excluded) to `to`, a waypoint
  // every 0.05 rad of the largest joint and at least min_steps.
  static void append_joint_line(const Eigen::VectorXd& from, const Eigen::VectorXd& to,
                                int min_steps, std::vector<Eigen::VectorXd>& out) {
    const int n =
        std::max(min_steps, static_cast<int>(std::ceil((to - from).cwiseAbs().maxCoeff() / 0.05)));
    for (int i = 1; i <= n; ++i) out.push_back(from + (to - from) * (static_cast<double>(i) / n));
  }

  // Back out the way the arm came in: from the waypoint of the last dock
  // path nearest the joints, backwards along its approach and transit, then
  // home. A straight joint-space line home from a dock configuration can
  // sweep the arm through the table or the target (it passes near the
  // straight-down posture), and an arm that pushes on the table turns the
  // rig on its pivot. The rig turns about an axis normal to the table, so
  // the way in stays clear of the table however far the rig has turned
  // since. False (plain stow) without a path, or when the arm is not
  // on it (more than 0.6 rad from every waypoint: an old path; a capture
  // search may have left the arm a few tenths of a radian off it).
  bool retrace(const Eigen::VectorXd& q, const Eigen::VectorXd& home,
               std::vector<Eigen::VectorXd>& out) {
    if (!path_.is_reference()) return false;
    const DockPath* p = nullptr;
    try {
      p = &path_.get();
    } catch (const exec::NodeFailure&) {
      return false;  // no path yet (the first attempt)
    }
    std::vector<const Eigen::VectorXd*> way;
    for (const auto& w : p->transit) way.push_back(&w);
    for (const auto& w : p->approach) way.push_back(&w);
    std::size_t nearest = way.size();
    double best = 0.6;
    for (std::size_t i = 0; i < way.size(); ++i) {
      if (way[i]->size() != q.size()) return false;
      const double d = (*way[i] - q).cwiseAbs().maxCoeff();
      if (d < best) {
        best = d;
        nearest = i;
      }
    }
    if (nearest == way.size()) {
      context().log("info", *this, "not on the last dock path: straight up, then home");
      return false;
    }
    context().log("info", *this,
                  fmt::format("back along the last dock path from its waypoint {} of {}",
                              nearest + 1, way.size()));
    for (std::size_t i = nearest + 1; i-- > 0;) out.push_back(*way[i]);
    const Eigen::VectorXd from = out.back();
    append_joint_line(from, home, 1, out);
    return true;
  }

  exec::Input<DockPath> path_;
};

}  // namespace

const NodeDeclaration& stow_node() { return declaration_of<Stow>(); }

}  // namespace dock6d::skills::nodes
