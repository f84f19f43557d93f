// The docking path the missions use (skills/docking/dock_path): straight
// and continuous on the dock axis during the approach, a solvable mating
// turn, a transit that keeps out of the target (via a sampled configuration
// when the direct one would cross it), clear reasons for what it cannot plan.
#include <gtest/gtest.h>

#include <random>

#include "skills/docking/dock_path.hpp"
#include "skills/plan/ik_solver.hpp"
#include "world/kinematics/pose_error.hpp"
#include "world/model/chain_io.hpp"

namespace dock6d::skills::docking {
namespace {

namespace k = world::kinematics;
namespace m = world::model;

// A target dock that a reachable configuration q_goal mates with at twist 0.
k::Pose target_for(const k::ChainKinematics& kin, const Eigen::VectorXd& q_goal) {
  return kin.end_dock(q_goal) * m::mated_connection(0.0).inverse();
}

struct Planner {
  m::Chain chain = m::load_default_arm(2);
  k::ChainKinematics kin{chain};
  std::unique_ptr<plan::IkSolver> solver = plan::make_ik_solver("fast", kin);
  std::unique_ptr<plan::IkSolver> tracker = make_tracking_solver(kin);
  std::optional<DockPath> plan(const k::Pose& target, const Eigen::VectorXd& q_now, const DockPathOptions& o,
                               std::string* why) {
    return plan_dock_path(kin, chain, *solver, *tracker, target, q_now, o, why);
  }
};

TEST(DockPathPlanner, ApproachIsStraightOnTheDockAxisAndContinuous) {
  Planner p;
  Eigen::VectorXd q_goal(6);
  q_goal << 0.4, 0.3, 0.6, 0.5, -0.2, 0.3;
  const k::Pose target = target_for(p.kin, q_goal);
  const DockPathOptions o;
  std::string why;
  const auto path = p.plan(target, Eigen::VectorXd::Zero(6), o, &why);
  ASSERT_TRUE(path.has_value()) << why;
  ASSERT_GE(path->approach.size(), 5u);
  // Mated: the end dock at the target's face, normals opposite.
  EXPECT_LT((path->dock.translation() - target.translation()).norm(), 1e-12);
  EXPECT_NEAR(path->dock.linear().col(2).dot(target.linear().col(2)), -1.0, 1e-12);
  const Eigen::Vector3d n = target.linear().col(2);
  double previous = 1e9;
  for (const auto& q : path->approach) {
    const k::Pose e = p.kin.end_dock(q);
    const Eigen::Vector3d d = e.translation() - target.translation();
    const double height = d.dot(n);
    EXPECT_LT((d - height * n).norm(), o.max_position_error_m + o.overtravel_m) << height;
    EXPECT_LT(k::angle_axis_error(e.linear(), path->dock.linear()), o.max_angle_error_rad);
    EXPECT_LT(height, previous) << "the approach moves towards the face";
    previous = height;
    EXPECT_TRUE(p.kin.within_limits(q));
  }
  EXPECT_NEAR(n.dot(p.kin.end_dock(path->approach.front()).translation() - target.translation()), o.standoff_m,
              o.max_position_error_m);
  EXPECT_NEAR(previous, -o.overtravel_m, o.max_position_error_m);
  // Continuity over the whole path: no joint jumps between waypoints.
  std::vector<Eigen::VectorXd> all = path->transit;
  all.insert(all.end(), path->approach.begin(), path->approach.end());
  for (std::size_t i = 1; i < all.size(); ++i)
    EXPECT_LE((all[i] - all[i - 1]).cwiseAbs().maxCoeff(), o.max_joint_jump_rad + 1e-12) << i;
}

TEST(DockPathPlanner, MatesAtOneOfTheDocksTurns) {
  Planner p;
  Eigen::VectorXd q_goal(6);
  q_goal << -0.3, 0.8, 0.7, 0.4, 0.5, 0.2;
  const k::Pose target = target_for(p.kin, q_goal);
  std::string why;
  const auto path = p.plan(target, Eigen::VectorXd::Zero(6), {}, &why);
  ASSERT_TRUE(path.has_value()) << why;
  bool one_of_the_turns = false;
  for (int t = 0; t < 4; ++t)
    one_of_the_turns |= k::angle_axis_error(path->dock.linear(), mated_pose(target, t, 4).linear()) < 1e-9;
  EXPECT_TRUE(one_of_the_turns);
  EXPECT_LT(path->dock_position_error_m, 0.0015);
}

TEST(DockPathPlanner, UnreachableAndBadInputAreClearReasons) {
  Planner p;
  k::Pose target = k::Pose::Identity();
  target.translation() = Eigen::Vector3d(0, 0, -2.0);  // 2 m below: out of reach
  std::string why;
  EXPECT_FALSE(p.plan(target, Eigen::VectorXd::Zero(6), {}, &why).has_value());
  EXPECT_NE(why.find("out of reach"), std::string::npos) << why;
  why.clear();
  EXPECT_FALSE(p.plan(target, Eigen::VectorXd::Zero(2), {}, &why).has_value());
  EXPECT_NE(why.find("2 joint values for a 6-joint arm"), std::string::npos) << why;
}

// From many starts, a usable path never brings the end dock below the
// pre-dock height within 80 mm of the target's axis during the transit;
// some starts need the via configuration.
TEST(DockPathPlanner, TransitKeepsOutOfTheTarget) {
  Planner p;
  Eigen::VectorXd q_goal(6);
  q_goal << 0.5, 0.2, 0.7, 0.6, -0.3, 0.3;
  const k::Pose target = target_for(p.kin, q_goal);
  const Eigen::Vector3d n = target.linear().col(2);
  const DockPathOptions o;
  std::mt19937_64 rng(17);
  int usable = 0, via = 0;
  for (int t = 0; t < 30; ++t) {
    Eigen::VectorXd q(6);
    for (int j = 0; j < 6; ++j)
      q[j] = std::uniform_real_distribution<double>(std::max(p.kin.lower()[j], -3.0),
                                                    std::min(p.kin.upper()[j], 3.0))(rng);
    std::string why;
    const auto path = p.plan(target, q, o, &why);
    if (!path) {
      EXPECT_FALSE(why.empty());
      continue;
    }
    ++usable;
    // The direct joint line from q to the first approach-side waypoint.
    bool direct_clear = true;
    for (const auto& w : path->transit) {
      const Eigen::Vector3d d = p.kin.end_dock(w).translation() - target.translation();
      const double h = d.dot(n);
      EXPECT_FALSE(h < o.standoff_m * 0.9 && (d - h * n).norm() < 0.08) << "start " << t;
    }
    const Eigen::VectorXd& last = path->transit.back();
    for (int i = 1; i <= 50; ++i) {
      const Eigen::VectorXd qi = q + (last - q) * (i / 50.0);
      const Eigen::Vector3d d = p.kin.end_dock(qi).translation() - target.translation();
      const double h = d.dot(n);
      if (h < o.standoff_m * 0.9 && (d - h * n).norm() < 0.08) direct_clear = false;
    }
    via += !direct_clear;
  }
  EXPECT_GE(usable, 15);
  EXPECT_GE(via, 1);
}

}  // namespace
}  // namespace dock6d::skills::docking
