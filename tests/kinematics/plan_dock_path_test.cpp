// The docking path: continuous, on the dock axis during the approach, within
// the joint speed limits, and clear statuses for targets it cannot dock.
#include <gtest/gtest.h>

#include <random>

#include "skills/plan/dock_path.hpp"
#include "world/kinematics/pose_error.hpp"
#include "world/model/chain_io.hpp"

namespace plan = dock6d::skills::plan;
namespace k = dock6d::world::kinematics;
namespace m = dock6d::world::model;

namespace {

// A target dock facing the end dock of a reachable configuration, 1 mm
// past the face so the approach has room: the end-dock pose at q_goal is the
// mated pose, so the target dock is that pose mated back.
k::Pose target_for(const k::ChainKinematics& kin, const Eigen::VectorXd& q_goal, double turn) {
  return kin.end_dock(q_goal) * m::mated_connection(turn).inverse();
}

TEST(DockPath, ApproachIsStraightOnTheDockAxis) {
  const k::ChainKinematics kin(m::load_default_arm(2));
  auto ik = plan::make_ik_solver("fast", kin);
  Eigen::VectorXd q_goal(6);
  q_goal << 0.4, 0.3, 0.6, 0.5, -0.2, 0.4;
  const k::Pose target = target_for(kin, q_goal, 0.0);
  const Eigen::VectorXd q_now = Eigen::VectorXd::Zero(6);
  plan::DockPathOptions o;
  const plan::DockPath path = plan::plan_dock_path(kin, *ik, q_now, target, o);
  ASSERT_TRUE(path.ok()) << path.message;
  EXPECT_EQ(path.status, plan::DockPathStatus::kOk) << path.message;
  ASSERT_GT(path.q.size(), path.approach_begin + 10);
  EXPECT_EQ(path.q.front(), q_now);
  // Mated goal: end dock at the target's face, normals opposite.
  EXPECT_LT((path.goal.translation() - target.translation()).norm(), 1e-12);
  EXPECT_NEAR(path.goal.linear().col(2).dot(target.linear().col(2)), -1.0, 1e-12);

  const Eigen::Vector3d n = target.linear().col(2);
  double previous_height = 1e9;
  for (std::size_t i = path.approach_begin; i < path.q.size(); ++i) {
    const k::Pose p = kin.end_dock(path.q[i]);
    const Eigen::Vector3d d = p.translation() - target.translation();
    const double height = d.dot(n);
    // On the axis (off it by the IK tolerance at most), facing the target.
    EXPECT_LT((d - height * n).norm(), 2e-5) << i;
    EXPECT_LT(k::angle_axis_error(p.linear(), path.goal.linear()), 2e-4) << i;
    EXPECT_LT(height, previous_height) << "the approach moves towards the face";
    previous_height = height;
  }
  EXPECT_NEAR(kin.end_dock(path.q[path.approach_begin]).translation().dot(n) -
                  target.translation().dot(n),
              o.standoff_m, 2e-5);
  EXPECT_NEAR(previous_height, -o.press_m, 2e-5);

  // Continuity and speed limits everywhere; times increase.
  for (std::size_t i = 1; i < path.q.size(); ++i) {
    const double dt = path.t_s[i] - path.t_s[i - 1];
    ASSERT_GT(dt, 0) << i;
    const Eigen::VectorXd dq = path.q[i] - path.q[i - 1];
    EXPECT_LE(dq.cwiseAbs().maxCoeff(), std::max(o.max_transfer_step_rad, o.max_approach_step_rad) + 1e-12);
    for (int j = 0; j < 6; ++j) {
      EXPECT_LE(std::abs(dq[j]) / dt, o.speed_fraction * kin.max_speed()[j] + 1e-9) << i << " " << j;
    }
    EXPECT_TRUE(kin.within_limits(path.q[i]));
  }
  // at() interpolates and clamps.
  EXPECT_EQ(path.at(-1.0), path.q.front());
  EXPECT_EQ(path.at(path.duration_s() + 1), path.q.back());
  const double tm = 0.5 * (path.t_s[1] + path.t_s[2]);
  EXPECT_LT((path.at(tm) - 0.5 * (path.q[1] + path.q[2])).norm(), 1e-12);
}

TEST(DockPath, PicksASolvableMatingTurn) {
  const k::ChainKinematics kin(m::load_default_arm(2));
  auto ik = plan::make_ik_solver("fast", kin);
  Eigen::VectorXd q_goal(6);
  q_goal << -0.3, 0.8, 0.7, 0.4, 0.5, 0.6;
  const k::Pose target = target_for(kin, q_goal, M_PI / 2);
  plan::DockPathOptions o;
  o.turns_deg = {90};
  const plan::DockPath path = plan::plan_dock_path(kin, *ik, Eigen::VectorXd::Zero(6), target, o);
  ASSERT_TRUE(path.ok()) << path.message;
  EXPECT_NEAR(path.turn_rad, M_PI / 2, 1e-12);
  EXPECT_LT(k::position_error(kin.end_dock(path.q.back()), path.goal), 0.002 + 1e-5);
}

TEST(DockPath, UnreachableTargetIsAClearStatus) {
  const k::ChainKinematics kin(m::load_default_arm(2));
  auto ik = plan::make_ik_solver("fast", kin, {{"max_attempts", 5}});
  k::Pose target = k::Pose::Identity();
  target.translation() = Eigen::Vector3d(0, 0, -2.0);  // 2 m below: out of reach
  const plan::DockPath path = plan::plan_dock_path(kin, *ik, Eigen::VectorXd::Zero(6), target);
  EXPECT_FALSE(path.ok());
  EXPECT_EQ(path.status, plan::DockPathStatus::kUnreachable);
  EXPECT_NE(path.message.find("no mating turn"), std::string::npos) << path.message;
  const plan::DockPath bad = plan::plan_dock_path(kin, *ik, Eigen::VectorXd::Zero(2), target);
  EXPECT_EQ(bad.status, plan::DockPathStatus::kInvalidInput);
}

}  // namespace

namespace {

// From many starts, a usable path never brings the end dock into the
// keep-out cylinder about the target during the transfer; some of those
// starts need the detour.
TEST(DockPath, TransferKeepsOutOfTheTargetZone) {
  const k::ChainKinematics kin(m::load_default_arm(2));
  auto ik = plan::make_ik_solver("fast", kin);
  Eigen::VectorXd q_goal(6);
  q_goal << 0.5, 0.2, 0.7, 0.6, -0.3, 0.5;
  const k::Pose target = target_for(kin, q_goal, 0.0);
  const Eigen::Vector3d n = target.linear().col(2);
  plan::DockPathOptions o;
  std::mt19937_64 rng(17);
  int usable = 0, detours = 0;
  for (int t = 0; t < 40; ++t) {
    Eigen::VectorXd q(6);
    for (int j = 0; j < 6; ++j) {
      q[j] = std::uniform_real_distribution<double>(kin.lower()[j], kin.upper()[j])(rng);
    }
    const plan::DockPath path = plan::plan_dock_path(kin, *ik, q, target, o);
    if (!path.ok()) {
      EXPECT_FALSE(path.message.empty());
      continue;
    }
    ++usable;
    detours += path.detour;
    for (std::size_t i = 1; i <= path.approach_begin; ++i) {
      const Eigen::Vector3d d = kin.end_dock(path.q[i]).translation() - target.translation();
      const double h = d.dot(n);
      EXPECT_FALSE(h < o.clearance_m && (d - h * n).norm() < o.keep_out_radius_m)
          << "start " << t << " waypoint " << i;
    }
  }
  EXPECT_GE(usable, 20);
  EXPECT_GE(detours, 1);
}

}  // namespace
