// dock: the final approach along the dock axis, the latch and its check,
// and the capture search after a miss, over the Robot interface only:
// encoders, joint commands, dock latch and status.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "skills/docking/dock_path.hpp"
#include "skills/nodes/all_nodes.hpp"
#include "skills/nodes/blackboard_types.hpp"
#include "skills/nodes/robot_action.hpp"

namespace dock6d::skills::nodes {
namespace {

// The capture search after a miss (search_m, search_step_m, search_lift_m
// and search_speed_rad_s).
struct CaptureSearchOptions {
  double reach_m = 0.0;  // 0: no search
  double step_m = 0.004;
  double lift_m = 0.003;
  double speed_rad_s = 0.25;
};

// What a mission sets (the meanings are in Dock::declare()).
struct DockOptions : ArmOptions {
  double speed_rad_s = 0.12;
  double latch_timeout_s = 1.5;
  double timeout_s = 40;
  CaptureSearchOptions search;
  double probe_m = 0.006;
};

class Dock final : public ArmNode<DockOptions> {
 public:
  // The node type: its parameters, with Options{} as their defaults, their
  // ranges and meanings.
  static Declaration<Dock> declare() {
    return Declaration<Dock>(
               "dock",
               "Final approach along the dock axis (on down it up to probe_m when it "
               "ends without a touch), latch where the docks meet, verify; after a miss "
               "a capture search (search_m); fails with dock_miss (and backs out to the "
               "pre-dock pose) when the latch does not hold")
        .input<DockPath>("path", "the path from plan_dock")
        .param("speed_rad_s", &DockOptions::speed_rad_s, "joint speed on the approach", above(0))
        .param("latch_timeout_s", &DockOptions::latch_timeout_s, "wait this long for the latch",
               above(0))
        .param("timeout_s", &DockOptions::timeout_s, "fail with timeout after this long", above(0))
        .param("search_m", member(&DockOptions::search, &CaptureSearchOptions::reach_m),
               "after a miss (in contact, or in the air), peck for the capture envelope this "
               "far either way across the bar (the mating pose shifted along arm-base y), "
               "where the rig carries the target (0: off)",
               at_least(0))
        .param("search_step_m", member(&DockOptions::search, &CaptureSearchOptions::step_m),
               "peck spacing (the envelope is 4 mm)", above(0))
        .param("search_lift_m", member(&DockOptions::search, &CaptureSearchOptions::lift_m),
               "lift this far off the face between pecks", above(0))
        .param("search_speed_rad_s",
               member(&DockOptions::search, &CaptureSearchOptions::speed_rad_s),
               "joint speed while searching", above(0))
        .param("probe_m", &DockOptions::probe_m,
               "no contact at the end of the approach: on down the axis this much further "
               "until the docks touch (the pecks of the search go as deep); 0: no further",
               at_least(0))
        .param("balance_wheel", &DockOptions::balance_wheel, kBalanceWheelDoc)
        .returns({codes::kDockMiss, codes::kTimeout});
  }

  Dock(exec::NodeArgs& a, SkillContext& ctx, const Options& o)
      : ArmNode(a, ctx, o), path_(a.input<DockPath>("path")) {}

 private:
  enum class Phase { kApproach, kProbe, kLatch, kSearch };
  Status start() override {
    const DockPath& p = path_.get();
    if (p.dof != ctx_.robot().chain().dof() || p.approach.empty())
      return fail(codes::kDockMiss, "the path does not fit the arm");
    if (ctx_.robot().dock_status().latched) return Status::kSuccess;
    follower_.start(p.approach, approach_move(o_.speed_rad_s, 2.0), ctx_.robot().now());
    phase_ = Phase::kApproach;
    searched_ = false;
    touched_ = false;
    return on_running();
  }
  Status running() override {
    world::Robot& robot = ctx_.robot();
    const double now = robot.now();
    if (elapsed() > o_.timeout_s) return fail(codes::kTimeout, "docking took too long");
    switch (phase_) {
      case Phase::kApproach: {
        touched_ = touched_ || robot.dock_status().contact;
        const auto s = follower_.step(robot, now);
        // In contact near the end of the approach, or arrived, or blocked by
        // the target (stalled in contact): try the latch.
        const bool near_end = follower_.index() + 2 >= follower_.size();
        const bool contact = robot.dock_status().contact;
        if (s == Move::kArrived && !contact && o_.probe_m > 0 && start_probe(now)) break;
        if (s == Move::kArrived || (s == Move::kStalled && contact) || (near_end && contact)) {
          start_latch(now);
        } else if (s == Move::kStalled) {
          return miss("the approach stalled before contact");
        }
        break;
      }
      case Phase::kProbe: {
        // On down the axis until the docks touch (a guarded move): the
        // located depth is off by a few mm (the camera's scale, the gear
        // play under the arm's weight), so the end dock can stop short.
        const auto s = follower_.step(robot, now);
        if (robot.dock_status().contact || s != Move::kMoving) start_latch(now);
        break;
      }
      case Phase::kLatch: {
        const world::DockStatus st = robot.dock_status();
        touched_ = touched_ || st.contact;
        if (st.latched) {
          context().log("info", *this, "latched");
          return Status::kSuccess;
        }
        // The latch reports why it did not close (or never reports: wait).
        if (!st.message.empty() || now - latch_start_s_ > o_.latch_timeout_s) {
          const std::string why = st.message.empty() ? "the latch did not close" : st.message;
          // A miss in contact (the docks met beside each other) or in the
          // air (on a tilted dock the shift across the bar is also a shift
          // along its axis: the end dock stops short of the face).
          if (o_.search.reach_m > 0 && !searched_ &&
              start_search(touched_ ? why : why + " (no contact)"))
            break;
          return miss(why);
        }
        break;
      }
      case Phase::kSearch: {
        // Latch whenever the docks touch; done when it holds. A touch that
        // does not latch ends the peck at once (back up to above it): an
        // arm pressing on the target or its wedge pushes the rig round.
        const bool contact = robot.dock_status().contact;
        if (contact) robot.command_latch(true);
        if (robot.dock_status().latched) {
          context().log("info", *this,
                        fmt::format("latched on the search, peck {} of {}", peck_ + 1, pecks_));
          return Status::kSuccess;
        }
        const Peck& pk = pecks_list_[static_cast<std::size_t>(peck_)];
        const std::size_t at = pk.begin + follower_.index();  // the waypoint the follower heads for
        if (contact && !backing_off_ && at >= pk.descent && at < pk.ascent) {
          back_off(now);
          break;
        }
        const auto s = follower_.step(robot, now);
        if (s == Move::kStalled && !backing_off_ && at < pk.ascent) {
          back_off(now);
          break;
        }
        if (s == Move::kArrived || s == Move::kStalled) {
          if (++peck_ >= pecks_)
            return miss(fmt::format("{}; no capture in {} pecks over +-{:.0f} mm across the bar",
                                    first_miss_, pecks_, o_.search.reach_m * 1000));
          start_peck(now);
        }
        break;
      }
    }
    return Status::kRunning;
  }
  // Hold where the docks met (pressing on past the mating pose pushes the
  // rig round on its pivot and the docks slide apart) and close the latch.
  void start_latch(double now) {
    world::Robot& robot = ctx_.robot();
    if (robot.dock_status().contact)
      follower_.hold_after_touch(robot);
    else
      follower_.stop_balance(robot);
    robot.command_latch(true);
    phase_ = Phase::kLatch;
    latch_start_s_ = now;
  }
  // Arrived at the end of the approach without touching: on along the axis,
  // up to probe_m further, slowly.
  bool start_probe(double now) {
    world::Robot& robot = ctx_.robot();
    const DockPath& p = path_.get();
    const ChainKinematics& kin = kin_.get(robot.chain());
    auto tracker = docking::make_tracking_solver(kin);
    const Pose from = kin.end_dock(p.approach.back());
    Pose to = from;
    to.translation() -= p.target_dock.linear().col(2) * o_.probe_m;
    Eigen::VectorXd q = p.approach.back();
    std::vector<Eigen::VectorXd> waypoints;
    std::string why_not;
    const int steps = std::max(1, static_cast<int>(std::ceil(o_.probe_m / 0.001)));
    if (!docking::cartesian_segment(*tracker, from, to, steps, q, waypoints, 0.0015,
                                    1.5 * M_PI / 180, 0.3, &why_not) ||
        waypoints.empty())
      return false;
    follower_.start(std::move(waypoints), approach_move(o_.search.speed_rad_s * 0.5, 2.0), now);
    phase_ = Phase::kProbe;
    context().log(
        "info", *this,
        fmt::format("no contact at the end of the approach: on down the axis up to {:.0f} mm",
                    o_.probe_m * 1000));
    return true;
  }
  // The rig turns on its pivot while the arm moves (the arm's swing breaks
  // the pivot's small static friction, and a table that is not level adds
  // to it), carrying the target across the bar (arm-base y) by an amount no
  // sensor sees once the camera is this close. A peck search along that
  // direction: lift search_lift_m off the dock axis, shift the mating pose
  // search_step_m along y, come down past it (as deep as the probe) and
  // latch on contact; +-1, +-2, ... steps out to search_m (half a step
  // either way along the bar first).
  bool start_search(const std::string& why) {
    searched_ = true;
    first_miss_ = why;
    world::Robot& robot = ctx_.robot();
    const DockPath& p = path_.get();
    const ChainKinematics& kin = kin_.get(robot.chain());
    auto tracker = docking::make_tracking_solver(kin);
    const Eigen::Vector3d n = p.target_dock.linear().col(2);
    // The rig's turn carries the target along the arm-base y (across the
    // bar), whatever way its dock faces: the pecks shift the whole mating
    // pose along y, so on a tilted dock they also shift it along the axis
    // (a miss there ends in the air beside the face, not on it).
    const Eigen::Vector3d across = Eigen::Vector3d::UnitY();
    if ((across - n * n.y()).norm() < 0.3)
      return false;  // the dock faces across the bar: y is its axis
    const Pose down0 =
        kin.end_dock(p.approach.back());  // the approach's end, just past the mating pose
    // Nearest first, either side in turn (which way the rig went is not
    // known); a near miss may be off along the bar instead: half a step
    // either way along it first.
    std::vector<Eigen::Vector3d> moves;
    const Eigen::Vector3d along = n.cross(across).normalized();
    moves.push_back(along * (o_.search.step_m / 2));
    moves.push_back(-along * (o_.search.step_m / 2));
    for (double d = o_.search.step_m; d <= o_.search.reach_m + 1e-9; d += o_.search.step_m) {
      moves.push_back(across * d);
      moves.push_back(-across * d);
    }
    std::vector<Eigen::VectorXd> waypoints;
    pecks_list_.clear();
    Eigen::VectorXd q = p.approach.back();
    Pose at = down0;
    std::string why_not;
    const auto go = [&](const Pose& to, double step) {
      const int steps = std::max(
          1, static_cast<int>(std::ceil((to.translation() - at.translation()).norm() / step)));
      const bool ok = docking::cartesian_segment(*tracker, at, to, steps, q, waypoints, 0.0015,
                                                 1.5 * M_PI / 180, 0.3, &why_not);
      at = to;
      return ok;
    };
    Pose up = down0;
    up.translation() += n * o_.search.lift_m;
    if (!go(up, 0.002)) return false;
    std::string pecks_at;  // mm across (and along, for the first two)
    for (const Eigen::Vector3d& d : moves) {
      Pose above = up, down = down0;
      above.translation() += d;
      down.translation() += d - n * o_.probe_m;  // as deep as the probe: each peck stops on a touch
      // A peck out of reach is skipped: back to where the last one ended.
      const std::size_t size = waypoints.size();
      const Eigen::VectorXd q_before = q;
      const Pose at_before = at;
      if (go(above, 0.003)) {
        const std::size_t descent = waypoints.size();
        if (go(down, 0.002)) {
          const std::size_t ascent = waypoints.size();
          if (!go(above, 0.002)) {
            waypoints.resize(size);
            q = q_before;
            at = at_before;
            continue;
          }
          pecks_list_.push_back({pecks_list_.empty() ? 0 : pecks_list_.back().end, descent, ascent,
                                 waypoints.size()});
          pecks_at += fmt::format("{}{:+.0f}", pecks_at.empty() ? "" : " ",
                                  (d.dot(across) + d.dot(along)) * 1000);
          continue;
        }
      }
      waypoints.resize(size);
      q = q_before;
      at = at_before;
    }
    pecks_ = static_cast<int>(pecks_list_.size());
    if (pecks_ == 0) return false;
    robot.command_latch(false);
    search_waypoints_ = std::move(waypoints);
    peck_ = 0;
    start_peck(robot.now());
    phase_ = Phase::kSearch;
    context().log("info", *this,
                  fmt::format("{}: searching across the bar ({} pecks, {:.0f} mm apart: {} mm)",
                              why, pecks_, o_.search.step_m * 1000, pecks_at));
    return true;
  }
  // Peck peck_: from where the last one ended (or the lift) over to above
  // it, down past the mating pose, and up again.
  void start_peck(double now) {
    const Peck& pk = pecks_list_[static_cast<std::size_t>(peck_)];
    follower_.start(std::vector<Eigen::VectorXd>(
                        search_waypoints_.begin() + static_cast<std::ptrdiff_t>(pk.begin),
                        search_waypoints_.begin() + static_cast<std::ptrdiff_t>(pk.end)),
                    approach_move(o_.search.speed_rad_s, 3.0), now);
    backing_off_ = false;
  }
  // Ends peck peck_ early: straight back up to above it, then the next peck.
  void back_off(double now) {
    const std::size_t above = pecks_list_[static_cast<std::size_t>(peck_)].descent - 1;
    follower_.start({search_waypoints_[above]}, approach_move(o_.search.speed_rad_s, 3.0), now);
    backing_off_ = true;
  }
  Status miss(const std::string& why) {
    world::Robot& robot = ctx_.robot();
    robot.command_latch(false);
    // Back out to the pre-dock pose so a retry starts clear of the target.
    robot.command_joints(path_.get().approach.front(), o_.speed_rad_s);
    return fail(codes::kDockMiss, why);
  }
  void on_halted() override { follower_.hold(ctx_.robot()); }

  // Moves near the target (the approach, the probe, the pecks): tight
  // tolerances, a short stall.
  static control::WaypointFollower::Options approach_move(double speed_rad_s, double stall_s) {
    return {.speed_rad_s = speed_rad_s,
            .lag_tol_rad = 0.02,
            .position_tol_rad = 0.006,
            .stall_s = stall_s};
  }

  exec::Input<DockPath> path_;
  double latch_start_s_ = 0;
  Phase phase_ = Phase::kApproach;
  bool searched_ = false, touched_ = false;
  std::string first_miss_;
  // The search's waypoints, one peck after the other: [begin, descent) moves
  // over above the peck, [descent, ascent) comes down, [ascent, end) goes up.
  struct Peck {
    std::size_t begin, descent, ascent, end;
  };
  std::vector<Eigen::VectorXd> search_waypoints_;
  std::vector<Peck> pecks_list_;
  int pecks_ = 0, peck_ = 0;
  bool backing_off_ = false;
};
}  // namespace

const NodeDeclaration& dock_node() { return declaration_of<Dock>(); }

}  // namespace dock6d::skills::nodes
