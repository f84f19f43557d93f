// view_target: moves the arm to where its camera sees the tag from close
// by and near the dock configuration, for a second, fine `locate`
// (skills/docking/view_pose.hpp), over the Robot interface: encoders, joint
// commands and the camera's intrinsics.
#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "skills/docking/dock_path.hpp"
#include "skills/docking/view_pose.hpp"
#include "skills/nodes/all_nodes.hpp"
#include "skills/nodes/arm_move_params.hpp"
#include "skills/nodes/blackboard_types.hpp"
#include "skills/nodes/robot_action.hpp"

namespace dock6d::skills::nodes {
namespace {

// What a mission sets (the meanings are in ViewTarget::declare()).
struct ViewTargetOptions : ArmOptions {
  double distance_m = 0.09;
  ArmMove move;
  double clearance_m = 0.04;
  double max_distance_rad = 3.0;
};

// Moves the arm to where its camera sees the tag from close by and near the
// dock configuration, for a second, fine `locate`: either a pose looking
// straight down the target dock's normal at the tag (skills/docking/
// view_pose.hpp: several distances, spins about the optical axis, tilts) or
// a waypoint of the planned transit that still sees it, whichever reachable
// one is nearest the dock configuration in joint space. The sighting is
// then taken with the arm and the rig much as they will be at the dock.
class ViewTarget final : public ArmNode<ViewTargetOptions> {
 public:
  // The node type: its parameters, with Options{} as their defaults, their
  // ranges and meanings.
  static Declaration<ViewTarget> declare() {
    return Declaration<ViewTarget>(
               "view_target",
               "Moves the arm so its camera looks straight down the target dock's normal at the "
               "tag "
               "from close by, in the planned mating orientation: a locate from there cancels the "
               "joints' gear play out of the final approach (stays put when no such pose is in "
               "reach, "
               "or all are farther than max_distance_rad from the dock configuration)")
        .input<Pose>("target", "the located target dock (arm-base frame)")
        .input<DockPath>("path", "a path from plan_dock (its dock orientation and pre-dock joints)")
        .param("distance_m", &ViewTargetOptions::distance_m,
               "camera to tag along the target's normal", above(0.02))
        .with(arm_move<ViewTargetOptions>(&ViewTargetOptions::move, "joint speed (largest joint)"))
        .param("clearance_m", &ViewTargetOptions::clearance_m,
               "the end dock stays this far out of the target's dock plane near it", at_least(0))
        .param("max_distance_rad", &ViewTargetOptions::max_distance_rad,
               "a view pose farther than this (joint-space norm) from the dock configuration "
               "is not worth the move: the arm stays where it is",
               above(0))
        .param("balance_wheel", &ViewTargetOptions::balance_wheel, kBalanceWheelDoc)
        .returns({codes::kIkUnreachable, codes::kTimeout, codes::kArmStalled});
  }

  ViewTarget(exec::NodeArgs& a, SkillContext& ctx, const Options& o)
      : ArmNode(a, ctx, o), target_(a.input<Pose>("target")), path_(a.input<DockPath>("path")) {}

 private:
  Status start() override {
    world::Robot& robot = ctx_.robot();
    const DockPath& p = path_.get();
    const world::model::Chain& chain = robot.chain();
    if (p.dof != chain.dof() || p.approach.empty())
      return fail(codes::kIkUnreachable, "the path does not fit the arm");
    const ChainKinematics& kin = kin_.get(chain);
    const Pose target = target_.get();
    const Eigen::Vector3d tag_in_dock = ctx_.target().dock_in_tag.inverse().translation();
    auto tracker = docking::make_tracking_solver(kin);
    const Eigen::VectorXd q_now = robot.joint_positions();
    const std::string why = "no pose that sees the tag is in reach";
    const Eigen::VectorXd& q_dock = p.approach.back();
    const Eigen::Vector3d normal = target.linear().col(2);
    const world::CameraIntrinsics k = ctx_.perception().intrinsics();
    const Pose tag_pose = target * ctx_.target().dock_in_tag.inverse();
    const auto sees_tag = [&](const Eigen::VectorXd& q) {
      return docking::tag_in_view(kin.camera(q), tag_pose, ctx_.target().tag_size_m, k.fx, k.fy,
                                  k.cx, k.cy, k.width_px, k.height_px);
    };
    // Nearest the dock configuration: the joints (and the load on their
    // gears) then change least between the sighting and the dock.
    const auto cost = [&](const Eigen::VectorXd& q) { return (q - q_dock).norm(); };
    double best = std::numeric_limits<double>::infinity();
    std::vector<Eigen::VectorXd> best_waypoints;
    std::string chosen;
    // (a) On the way: a transit waypoint that sees the tag (the transit is
    // the planner's, checked clear of the target).
    for (std::size_t i = 0; i < p.transit.size(); ++i) {
      const double c = cost(p.transit[i]);
      if (c >= best || !sees_tag(p.transit[i])) continue;
      best = c;
      best_waypoints.assign(p.transit.begin(),
                            p.transit.begin() + static_cast<std::ptrdiff_t>(i) + 1);
      chosen = fmt::format("transit waypoint {} of {}", i + 1, p.transit.size());
    }
    // (b) Looking straight down the normal at the tag, from several
    // distances, spun about the optical axis and tilted, in the planned
    // mating orientation.
    docking::ViewPoseOptions vo;
    vo.distances_m = {o_.distance_m, o_.distance_m + 0.02, o_.distance_m + 0.04,
                      o_.distance_m + 0.06};
    vo.spins = 24;
    vo.tilts_rad = {0.0, 0.25, 0.45};
    vo.tilt_azimuths = 6;
    for (const Pose& view : docking::view_pose_candidates(
             target, p.dock.linear(), chain.camera_in_end_dock, tag_in_dock, vo)) {
      // Solved from the pre-dock configuration, so the view pose is on the
      // dock's branch. It need not be exact (the tag only has to be in
      // view): a few mm and degrees off will do.
      const plan::IkResult rv = tracker->solve(view, p.approach.front());
      if (rv.position_error_m > 0.004 || rv.rotation_error_rad > 4 * M_PI / 180) continue;
      const double c = cost(rv.q);
      if (c >= best || !sees_tag(rv.q)) continue;
      // Joint space from here, kept clear of the target.
      std::vector<Eigen::VectorXd> waypoints;
      const int n =
          std::max(2, static_cast<int>(std::ceil((rv.q - q_now).cwiseAbs().maxCoeff() / 0.05)));
      bool clear = true;
      for (int i = 1; i <= n && clear; ++i) {
        const Eigen::VectorXd qi = q_now + (rv.q - q_now) * (static_cast<double>(i) / n);
        const Eigen::Vector3d off = kin.end_dock(qi).translation() - target.translation();
        const double height = normal.dot(off);
        if (height < o_.clearance_m && (off - normal * height).norm() < 0.1) clear = false;
        waypoints.push_back(qi);
      }
      if (!clear) continue;
      best = c;
      best_waypoints = std::move(waypoints);
      chosen = "view pose " + format_pose(view);
    }
    if (!best_waypoints.empty() && best > o_.max_distance_rad) {
      // Far from the dock configuration the move there and back turns the
      // rig more than a second look gains: look from where the arm is.
      context().log("info", *this,
                    fmt::format("{} is {:.2f} rad from the dock configuration (> {:.2f}): staying",
                                chosen, best, o_.max_distance_rad));
      return Status::kSuccess;
    }
    if (!best_waypoints.empty()) {
      context().log("info", *this,
                    fmt::format("{} ({:.2f} rad from the dock configuration)", chosen, best));
      follower_.start(std::move(best_waypoints), o_.move.follower(), robot.now());
      return on_running();
    }
    // The second look is a refinement: without a view pose the next
    // locate looks from where the arm is (it saw the tag there).
    context().log("info", *this, why + ": staying");
    return Status::kSuccess;
  }
  Status running() override {
    const Status s = follow([this] {
      return fmt::format("no progress to the view pose ({:.3f} rad off)", follower_.error_rad());
    });
    if (s != Status::kRunning) return s;
    if (elapsed() > o_.move.timeout_s)
      return fail(codes::kTimeout, "the move to the view pose took too long");
    return Status::kRunning;
  }
  void on_halted() override { follower_.hold(ctx_.robot()); }

  exec::Input<Pose> target_;
  exec::Input<DockPath> path_;
};

}  // namespace

const NodeDeclaration& view_target_node() { return declaration_of<ViewTarget>(); }

}  // namespace dock6d::skills::nodes
