// lift: lifts the docked target clear of the table and holds it
// (skills/docking/dock_path.hpp: proximal_lift, else every joint), over the
// Robot interface: encoders, joint commands, dock status.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "skills/docking/dock_path.hpp"
#include "skills/nodes/all_nodes.hpp"
#include "skills/nodes/robot_action.hpp"

namespace dock6d::skills::nodes {
namespace {

// What a mission sets (the meanings are in Lift::declare()).
struct LiftOptions : ArmOptions {
  double height_m = 0.05;
  double speed_rad_s = 0.3;
  double hold_s = 2.0;
};

class Lift final : public ArmNode<LiftOptions> {
 public:
  using ArmNode::ArmNode;

  // The node type: its parameters, with Options{} as their defaults, their
  // ranges and meanings.
  static Declaration<Lift> declare() {
    return Declaration<Lift>("lift",
                             "Lifts the docked target clear (back out along the dock axis, or "
                             "straight up) and holds it; fails with lift_failed")
        .param("height_m", &LiftOptions::height_m, "how far up", above(0))
        .param("speed_rad_s", &LiftOptions::speed_rad_s, "joint speed", above(0))
        .param("hold_s", &LiftOptions::hold_s, "hold it there this long", at_least(0))
        .param("balance_wheel", &LiftOptions::balance_wheel, kBalanceWheelDoc)
        .returns({codes::kLiftFailed});
  }

 private:
  Status start() override {
    world::Robot& robot = ctx_.robot();
    if (!robot.dock_status().latched) return fail(codes::kLiftFailed, "nothing is latched to lift");
    const ChainKinematics& kin = kin_.get(robot.chain());
    const Eigen::VectorXd q = robot.joint_positions();
    const Pose from = kin.end_dock(q);
    // Lift with the joints before the last module, the docked pair held as
    // it mated (no new contact between the arm's last module and the
    // target), along docking::lift_direction, far enough to rise height_m.
    const Eigen::Vector3d dir = docking::lift_direction(from);
    std::vector<Eigen::VectorXd> waypoints;
    std::string why;
    // With the proximal joints first; then with every joint, the end dock
    // keeping its orientation (a latch found by the capture search can leave
    // the arm where the proximal joints alone do not reach); then the same
    // for a shorter lift (clear of the table is what counts).
    bool planned = false;
    std::string why_all, how;
    for (const double h : {o_.height_m, 0.6 * o_.height_m, 0.4 * o_.height_m}) {
      waypoints.clear();
      if (docking::proximal_lift(kin, robot.chain(), q, h, waypoints, &why)) {
        planned = true;
        how = fmt::format("{:.0f} mm with the proximal joints", h * 1000);
        break;
      }
      waypoints.clear();
      Pose to = from;
      to.translation() += dir * h;
      Eigen::VectorXd qq = q;
      auto tracker = docking::make_tracking_solver(kin);
      const int steps = std::max(2, static_cast<int>(std::ceil(h * dir.norm() / 0.005)));
      if (docking::cartesian_segment(*tracker, from, to, steps, qq, waypoints, 0.004,
                                     3 * M_PI / 180, 0.3, &why_all)) {
        planned = true;
        how =
            fmt::format("{:.0f} mm with every joint (the proximal ones alone: {})", h * 1000, why);
        break;
      }
    }
    if (!planned)
      return fail(codes::kLiftFailed, "cannot lift: " + why + "; with every joint: " + why_all);
    context().log("info", *this, "lifting " + how);
    follower_.start(std::move(waypoints),
                    {.speed_rad_s = o_.speed_rad_s, .lag_tol_rad = 0.03, .stall_s = 3.0},
                    robot.now());
    holding_ = false;
    return on_running();
  }
  Status running() override {
    world::Robot& robot = ctx_.robot();
    if (!robot.dock_status().latched)
      return fail(codes::kLiftFailed, "the target came off the dock");
    if (!holding_) {
      const auto s = follower_.step(robot, robot.now());
      if (s == Move::kStalled)
        return fail(codes::kLiftFailed,
                    fmt::format("the arm could not lift the target (joint {} {:.3f} rad off)",
                                follower_.worst_joint(), follower_.error_rad()));
      if (s == Move::kArrived) {
        holding_ = true;
        hold_start_s_ = robot.now();
      }
      return Status::kRunning;
    }
    if (robot.now() - hold_start_s_ >= o_.hold_s) return Status::kSuccess;
    return Status::kRunning;
  }

  bool holding_ = false;
  double hold_start_s_ = 0;
};
}  // namespace

const NodeDeclaration& lift_node() { return declaration_of<Lift>(); }

}  // namespace dock6d::skills::nodes
