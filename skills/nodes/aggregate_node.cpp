// aggregate: makes the docked module part of the arm (Robot::
// aggregate_latched_module) and moves the new, longer arm's end dock to a
// pose the shorter arm could not reach.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>
#include <vector>

#include "skills/docking/dock_path.hpp"
#include "skills/docking/reach_path.hpp"
#include "skills/nodes/all_nodes.hpp"
#include "skills/nodes/blackboard_types.hpp"
#include "skills/nodes/robot_action.hpp"
#include "skills/plan/ik_solver.hpp"

namespace dock6d::skills::nodes {
namespace {

// What a mission sets (the meanings are in Aggregate::declare()).
struct AggregateOptions : ArmOptions {
  std::vector<double> reach_position_m = {0.0, 0.2, -0.37};
  std::vector<double> reach_rpy_deg = {180, 0, 0};
  double speed_rad_s = 0.3;
  bool move = true;
  std::vector<double> search_pose_deg = {};
  std::vector<double> search_via_deg = {};
  int search_via_tries = 3000;
  double search_pose_speed_rad_s = 0.3;
  double search_camera_tol_m = 0.005;
};

class Aggregate final : public ArmNode<AggregateOptions> {
 public:
  // The node type: its parameters, with Options{} as their defaults, their
  // ranges and meanings.
  static Declaration<Aggregate> declare() {
    return Declaration<Aggregate>(
               "aggregate",
               "Makes the docked module part of the arm (6 -> 9 DOF) and moves the "
               "new end dock to a pose the shorter arm cannot reach")
        .param("reach_position_m", &AggregateOptions::reach_position_m,
               "the new end dock's goal position (arm-base frame)")
        .param("reach_rpy_deg", &AggregateOptions::reach_rpy_deg,
               "its orientation, roll pitch yaw (arm-base frame)")
        .param("speed_rad_s", &AggregateOptions::speed_rad_s, "joint speed", above(0))
        .param("move", &AggregateOptions::move, "false: only aggregate")
        .param("balance_wheel", &AggregateOptions::balance_wheel, kBalanceWheelDoc)
        .param("search_pose_deg", &AggregateOptions::search_pose_deg,
               "instead of the reach: the grown arm's joint angles to go to (one per joint "
               "of the grown arm), its search pose for the next module; `stow` returns "
               "there from then on (empty: the reach)")
        .param("search_via_deg", &AggregateOptions::search_via_deg,
               "with search_pose_deg: joint angles of the grown arm that the way there "
               "passes through (straight joint-space lines to it and on), instead of backing "
               "out along `path` and turning the first joints first (empty: that way)")
        .param("search_via_tries", &AggregateOptions::search_via_tries,
               "with search_pose_deg: when the reach planner refuses the way there, this "
               "many seeded via poses are tried (from the joints as they are; the first whose "
               "way keeps the planner's limits is taken; 0: none)",
               at_least(0))
        .param("search_camera_tol_m", &AggregateOptions::search_camera_tol_m,
               "with search_pose_deg: a goal the reach planner finds instead is taken only "
               "if it puts the camera within this of where search_pose_deg does (else "
               "ik_unreachable: a search from elsewhere would not see the next module)",
               above(0))
        .param("search_pose_speed_rad_s", &AggregateOptions::search_pose_speed_rad_s,
               "joint speed on the way to search_pose_deg", above(0))
        .input<DockPath>("path",
                         "with search_pose_deg: the dock path the module was docked along (e.g. "
                         "\"{path}\"): the arm backs out along it, the new module's joints held, "
                         "before it turns to the search pose")
        .optional()
        .returns({codes::kAggregateFailed, codes::kIkUnreachable, codes::kLiftFailed,
                  codes::kArmStalled});
  }

  Aggregate(exec::NodeArgs& a, SkillContext& ctx, const Options& o) : ArmNode(a, ctx, o) {
    if (a.has("path")) path_ = a.input<DockPath>("path");
    const std::vector<double>& p = o.reach_position_m;
    const std::vector<double>& r = o.reach_rpy_deg;
    if (p.size() != 3 || r.size() != 3)
      throw exec::BuildError(
          "reach_position_m and reach_rpy_deg need 3 numbers each (expected [x, y, z])");
    reach_ = Pose::Identity();
    reach_.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
    const double k = M_PI / 180;
    reach_.linear() = (Eigen::AngleAxisd(r[2] * k, Eigen::Vector3d::UnitZ()) *
                       Eigen::AngleAxisd(r[1] * k, Eigen::Vector3d::UnitY()) *
                       Eigen::AngleAxisd(r[0] * k, Eigen::Vector3d::UnitX()))
                          .toRotationMatrix();
  }

 private:
  Status start() override {
    world::Robot& robot = ctx_.robot();
    // How close the arm as it is now can get to the reach pose.
    const world::model::Chain before = robot.chain();
    const ChainKinematics kin_before(before);
    const double before_error = plan::make_ik_solver("fast", kin_before)
                                    ->solve(reach_, robot.joint_positions())
                                    .position_error_m;
    std::string why;
    if (!robot.aggregate_latched_module(&why)) return fail(codes::kAggregateFailed, why);
    const world::model::Chain& after = robot.chain();
    context().log("info", *this,
                  fmt::format("aggregated: {} -> {} DOF", before.dof(), after.dof()));
    // A module carried and another docked later (a world of several
    // targets): the end dock is free again after the aggregation; only a
    // module still latched can come off while the arm moves.
    latched_after_ = robot.dock_status().latched;
    first_carried_ = static_cast<int>(before.modules.size());
    kin_first_dof_ = before.dof();
    if (!o_.move) return Status::kSuccess;
    if (!o_.search_pose_deg.empty()) return start_search_pose(after);
    const ChainKinematics& kin = kin_.get(after);
    auto solver = plan::make_ik_solver("fast", kin);
    const Eigen::VectorXd q = robot.joint_positions();
    // Planned with the longer chain: the carried module's weight on the
    // joints, its boxes clear of the floor and the bar. A reach it cannot
    // make from here is refused now, not found as a stall on the way.
    // The move proposed first (the one the node always made): a Cartesian
    // line of the end dock from here, else a joint-space line to the goal
    // the solver finds from here. Taken when it keeps the limits.
    std::vector<Eigen::VectorXd> proposed;
    const plan::IkResult goal = solver->solve(reach_, q);
    if (goal.position_error_m <= 0.002 && goal.rotation_error_rad <= 2 * M_PI / 180) {
      Eigen::VectorXd qq = q;
      const Pose from = kin.end_dock(q);
      const int steps = std::max(
          4,
          static_cast<int>(std::ceil((from.translation() - reach_.translation()).norm() / 0.01)));
      auto follow = docking::make_tracking_solver(kin);
      std::string unused;
      if (!docking::cartesian_segment(*follow, from, reach_, steps, qq, proposed, 0.01,
                                      5 * M_PI / 180, 0.6, &unused)) {
        proposed.clear();
        const int n =
            std::max(4, static_cast<int>(std::ceil((goal.q - q).cwiseAbs().maxCoeff() / 0.05)));
        for (int i = 1; i <= n; ++i)
          proposed.push_back(q + (goal.q - q) * (static_cast<double>(i) / n));
      }
    }
    docking::ReachPathOptions ro;
    ro.speed_rad_s = o_.speed_rad_s;
    ro.first_carried_module = static_cast<int>(before.modules.size());
    const std::optional<docking::ReachPath> path =
        docking::plan_reach_path(kin, after, *solver, reach_, q, ro, &why, proposed);
    if (!path) return fail(codes::kIkUnreachable, why);
    context().log(
        "info", *this,
        fmt::format(
            "new reach: the {}-DOF arm gets within {:.1f} mm of {}, the {}-DOF "
            "arm within {:.1f} mm (gravity load {:.0f} % of a joint's limit, {} of {} proposed)",
            after.dof(), path->position_error_m * 1000, format_pose(reach_), before.dof(),
            before_error * 1000, path->worst_torque_ratio * 100,
            path->proposed ? "the move" : "not the move", proposed.size()));
    blackboard().set<double>("reach_error_before_m", before_error);
    blackboard().set<double>("reach_error_after_m", path->position_error_m);
    std::vector<Eigen::VectorXd> waypoints = path->waypoints;
    follower_.start(std::move(waypoints), {.speed_rad_s = path->speed_rad_s}, robot.now());
    return Status::kRunning;
  }
  Status running() override {
    world::Robot& robot = ctx_.robot();
    if (latched_after_ && !robot.dock_status().latched)
      return fail(codes::kLiftFailed, "the module came off while reaching");
    return follow([this] {
      return fmt::format("the longer arm stalled on its way ({:.3f} rad off, joint {})",
                         follower_.error_rad(), follower_.worst_joint());
    });
  }

  // A straight joint-space line to search_pose_deg (a waypoint every
  // 0.05 rad of the joint that turns most); the pose becomes the home
  // `stow` returns to.
  Status start_search_pose(const world::model::Chain& after) {
    world::Robot& robot = ctx_.robot();
    if (static_cast<int>(o_.search_pose_deg.size()) != after.dof())
      return fail(codes::kIkUnreachable,
                  fmt::format("search_pose_deg has {} angles, the grown arm {} joints",
                              o_.search_pose_deg.size(), after.dof()));
    const ChainKinematics& kin = kin_.get(after);
    Eigen::VectorXd goal(after.dof());
    for (int i = 0; i < after.dof(); ++i)
      goal[i] = o_.search_pose_deg[static_cast<std::size_t>(i)] * M_PI / 180;
    if (!kin.within_limits(goal))
      return fail(codes::kIkUnreachable, "search_pose_deg is outside the joint limits");
    const Eigen::VectorXd q = robot.joint_positions();
    // The straight joint-space line, proposed to the reach planner with the
    // grown chain: taken when it keeps the carried modules' gravity load,
    // the floor, the bar and their own boxes within the limits, at the
    // planner's gravity-aware speed; otherwise the planner's own way to the
    // same end-dock pose (and that goal becomes the search pose).
    std::vector<Eigen::VectorXd> proposed;
    Eigen::VectorXd from = q;
    Eigen::VectorXd mid = goal;
    if (!o_.search_via_deg.empty()) {
      // The mission's way: through the via pose.
      if (static_cast<int>(o_.search_via_deg.size()) != after.dof())
        return fail(codes::kIkUnreachable,
                    fmt::format("search_via_deg has {} angles, the grown arm {} joints",
                                o_.search_via_deg.size(), after.dof()));
      for (int i = 0; i < after.dof(); ++i)
        mid[i] = o_.search_via_deg[static_cast<std::size_t>(i)] * M_PI / 180;
      if (!kin.within_limits(mid))
        return fail(codes::kIkUnreachable, "search_via_deg is outside the joint limits");
    } else {
      back_out(q, proposed);
      if (!proposed.empty()) from = proposed.back();
      // Then the arm's first joints to the search pose, the new module still
      // hanging as it was carried, and last the new module's joints.
      mid.tail(goal.size() - kin_first_dof_) = from.tail(goal.size() - kin_first_dof_);
    }
    const std::size_t back = proposed.size();
    for (const Eigen::VectorXd* to : {&mid, &goal})
      append_joint_line(proposed.empty() ? q : proposed.back(), *to, proposed);
    const std::size_t turn = proposed.size() - (proposed.size() - back) / 2;
    auto solver = plan::make_ik_solver("fast", kin);
    docking::ReachPathOptions ro;
    ro.speed_rad_s = o_.search_pose_speed_rad_s;
    ro.first_carried_module = first_carried_;
    std::string why;
    std::optional<docking::ReachPath> path =
        docking::plan_reach_path(kin, after, *solver, kin.end_dock(goal), q, ro, &why, proposed);
    if ((!path || !path->proposed) && o_.search_via_tries > 0) {
      int tries = 0;
      std::optional<docking::ReachPath> via = search_via(kin, after, *solver, q, goal, ro, &tries);
      context().log("info", *this,
                    via ? fmt::format("the proposed way to the search pose is refused; a via pose "
                                      "whose way keeps the limits found in {} tries",
                                      tries)
                        : fmt::format("the proposed way to the search pose is refused, and none "
                                      "of {} via poses keeps the limits",
                                      tries));
      if (via) path = std::move(via);
    }
    if (!path || !path->proposed) {
      // What binds on the proposed way: the lowest and highest box of the
      // modules past the first, the gravity load and the carried modules'
      // box contacts, at the start, on the way (worst) and at the goal.
      const Eigen::Vector2d z0 = docking::box_z_range(kin, after, q, 0);
      const std::size_t ends[] = {back, turn, proposed.size()};
      const bool via = !o_.search_via_deg.empty();
      const char* names[] = {"back out", via ? "to the via pose" : "first joints",
                             via ? "on to the search pose" : "new module's joints"};
      std::size_t i0 = 0;
      for (int st = 0; st < 3; ++st) {
        double low = 1e9, high = -1e9, load = 0;
        int touch = 0;
        for (std::size_t i = i0; i < ends[st]; ++i) {
          const Eigen::VectorXd& w = proposed[i];
          const Eigen::Vector2d z = docking::box_z_range(kin, after, w, 1);
          low = std::min(low, z.x()), high = std::max(high, z.y());
          load = std::max(load, docking::gravity_torque_ratio(kin, after, w));
          touch = std::max(touch, docking::carried_module_contacts(kin, after, w, first_carried_,
                                                                   ro.self_clearance_m));
        }
        i0 = ends[st];
        context().log("warn", *this,
                      fmt::format("the way to the search pose, {}: boxes past the first module "
                                  "from z {:.3f} to {:.3f} m (the lowest box at the start {:.3f} "
                                  "m), gravity load up to {:.0f} %, {} box contacts",
                                  names[st], low, high, z0.x(), load * 100, touch));
      }
    }
    if (!path) return fail(codes::kIkUnreachable, "to the search pose: " + why);
    if (!path->proposed) {
      // The planner's goal reaches the same end-dock pose, but the camera
      // sits on the arm's own end module, not on the grown arm's end: a goal
      // that moves it would search from elsewhere (seed 1 of twice near:
      // 1600 s of search never saw the next marker).
      const double moved_m =
          (kin.camera(path->goal).translation() - kin.camera(goal).translation()).norm();
      if (moved_m > o_.search_camera_tol_m)
        return fail(codes::kIkUnreachable,
                    fmt::format("to the search pose: no way there keeps the reach planner's "
                                "limits, and its own goal for the same end-dock pose puts the "
                                "camera {:.0f} mm from where search_pose_deg does",
                                moved_m * 1000));
    }
    ctx_.set_start_joints(path->goal);
    // The proposed line keeps its speed in the planner; a heavy load halves it here too.
    const double speed = path->proposed && path->worst_torque_ratio > ro.slow_torque_ratio
                             ? path->speed_rad_s / 2
                             : path->speed_rad_s;
    context().log("info", *this,
                  fmt::format("to the {}-DOF arm's search pose ({} waypoints, {}, gravity load "
                              "{:.0f} % of a joint's limit, {:.2f} rad/s)",
                              after.dof(), path->waypoints.size(),
                              path->proposed ? "the straight line" : "a planned goal",
                              path->worst_torque_ratio * 100, speed));
    std::vector<Eigen::VectorXd> waypoints = path->waypoints;
    follower_.start(std::move(waypoints), {.speed_rad_s = speed}, robot.now());
    return Status::kRunning;
  }

  // Straight joint-space lines, a waypoint every 0.03 rad of the joint that
  // turns most (at least 4). `a` by value: it may be out.back().
  static void append_joint_line(const Eigen::VectorXd a, const Eigen::VectorXd& b,
                                std::vector<Eigen::VectorXd>& out) {
    const int n = std::max(4, static_cast<int>(std::ceil((b - a).cwiseAbs().maxCoeff() / 0.03)));
    for (int i = 1; i <= n; ++i) out.push_back(a + (b - a) * (static_cast<double>(i) / n));
  }

  // Seeded via poses v (a fixed stream: the run stays deterministic) for
  // the way q -> v -> goal, each checked by the reach planner as the
  // proposed move; the first it takes. A via draws every joint within its
  // limits, the joints either side of the newest latched dock within 25 deg
  // (they turn about 27 deg free), every second one the first joint between
  // its start and goal, every third one the new module's joints at the goal.
  std::optional<docking::ReachPath> search_via(const ChainKinematics& kin,
                                               const world::model::Chain& chain,
                                               plan::IkSolver& solver, const Eigen::VectorXd& q,
                                               const Eigen::VectorXd& goal,
                                               docking::ReachPathOptions ro, int* tries) {
    ro.seeds = 0;  // only the proposed way is of interest
    std::mt19937_64 rng(11);
    const auto unit = [&rng] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
    const int n = kin.dof();
    for (*tries = 1; *tries <= o_.search_via_tries; ++*tries) {
      const int t = *tries - 1;
      Eigen::VectorXd v(n);
      for (int k = 0; k < n; ++k) {
        const double lo = std::max(kin.lower()[k], -M_PI), hi = std::min(kin.upper()[k], M_PI);
        v[k] = lo + unit() * (hi - lo);
      }
      for (const int k : {kin_first_dof_ - 1, kin_first_dof_})
        if (k >= 0 && k < n) v[k] = (unit() - 0.5) * 50 * M_PI / 180;
      if (t % 2) v[0] = q[0] + unit() * (goal[0] - q[0]);
      if (t % 3 == 0) v.tail(n - kin_first_dof_) = goal.tail(n - kin_first_dof_);
      std::vector<Eigen::VectorXd> way;
      append_joint_line(q, v, way);
      append_joint_line(v, goal, way);
      std::string unused;
      std::optional<docking::ReachPath> p =
          docking::plan_reach_path(kin, chain, solver, kin.end_dock(goal), q, ro, &unused, way);
      if (p && p->proposed) return p;
    }
    *tries = o_.search_via_tries;
    return std::nullopt;
  }

  // Back out along the dock path's approach the module was docked along
  // (newest first, from its waypoint nearest the arm's first joints), the carried module's
  // joints held where they are; nothing when there is no path or the arm is
  // not on it.
  void back_out(const Eigen::VectorXd& q, std::vector<Eigen::VectorXd>& out) {
    if (!path_.is_reference()) return;
    const DockPath* p = nullptr;
    try {
      p = &path_.get();
    } catch (const exec::NodeFailure&) {
      return;
    }
    // Only the approach (up the dock axis): the transit, with the new
    // module hanging from the end dock, overloads the joints and sweeps the
    // module to the bar (seed 1 of twice near: 116 % of a joint's limit).
    std::vector<const Eigen::VectorXd*> way;
    for (const auto& w : p->approach) way.push_back(&w);
    std::size_t nearest = way.size();
    double best = 0.6;
    for (std::size_t i = 0; i < way.size(); ++i) {
      const auto k = way[i]->size();
      if (k >= q.size()) return;
      const double d = (*way[i] - q.head(k)).cwiseAbs().maxCoeff();
      if (d < best) best = d, nearest = i;
    }
    if (nearest == way.size()) return;
    context().log("info", *this,
                  fmt::format("back along the dock path from its waypoint {} of {}, the new "
                              "module's joints held",
                              nearest + 1, way.size()));
    for (std::size_t i = nearest + 1; i-- > 0;) {
      Eigen::VectorXd w = q;
      w.head(way[i]->size()) = *way[i];
      out.push_back(w);
    }
  }

  exec::Input<DockPath> path_;
  Pose reach_ = Pose::Identity();
  bool latched_after_ = true;
  int first_carried_ = -1;
  int kin_first_dof_ = 0;
};
}  // namespace

const NodeDeclaration& aggregate_node() { return declaration_of<Aggregate>(); }

}  // namespace dock6d::skills::nodes
