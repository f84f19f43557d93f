// The aggregated arm's reach planner: gravity torques against the potential
// energy's slope, refusals at planning (out of reach, over the torque limit,
// through the floor), and the limits held along every planned move.
#include "skills/docking/reach_path.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "skills/docking/dock_path.hpp"
#include "world/model/chain_io.hpp"

namespace dock6d::skills::docking {
namespace {

namespace k = world::kinematics;
namespace m = world::model;

// The potential energy of the chain's links at q (gravity along -z).
double potential_j(const k::ChainKinematics& kin, const m::Chain& chain, const Eigen::VectorXd& q) {
  double v = 0;
  for (int mi = 0; mi < static_cast<int>(chain.modules.size()); ++mi) {
    const auto& links = chain.modules[static_cast<std::size_t>(mi)].links;
    for (int l = 0; l < static_cast<int>(links.size()); ++l)
      v += links[static_cast<std::size_t>(l)].mass_kg * 9.81 *
           (kin.frame(q, kin.link_ref(mi, l)) * links[static_cast<std::size_t>(l)].com).z();
  }
  return v;
}

TEST(ReachPath, GravityTorquesAreThePotentialsSlope) {
  const m::Chain chain = m::load_default_arm(3);
  const k::ChainKinematics kin(chain);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.2, 1.2);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd q(kin.dof());
    for (int i = 0; i < kin.dof(); ++i) q[i] = u(rng);
    const Eigen::VectorXd tau = gravity_torques(kin, chain, q);
    ASSERT_EQ(tau.size(), 9);
    for (int i = 0; i < kin.dof(); ++i) {
      Eigen::VectorXd a = q, b = q;
      a[i] -= 1e-6;
      b[i] += 1e-6;
      const double slope = (potential_j(kin, chain, b) - potential_j(kin, chain, a)) / 2e-6;
      EXPECT_NEAR(tau[i], -slope, 1e-6) << "joint " << i;
    }
  }
  // Hanging straight down, nothing loads the joints.
  EXPECT_LT(gravity_torque_ratio(kin, chain, Eigen::VectorXd::Zero(9)), 1e-9);
}

TEST(ReachPath, OutOfReachIsRefusedAtPlanning) {
  const m::Chain chain = m::load_default_arm(3);
  const k::ChainKinematics kin(chain);
  auto solver = plan::make_ik_solver("fast", kin);
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = Eigen::Vector3d(0.0, 0.9, -0.3);  // longer than the 3-module arm
  std::string why;
  const auto p =
      plan_reach_path(kin, chain, *solver, far, Eigen::VectorXd::Zero(9), ReachPathOptions{}, &why);
  EXPECT_FALSE(p.has_value());
  EXPECT_NE(why.find("cannot reach the pose"), std::string::npos) << why;
}

TEST(ReachPath, AStretchedOutGoalIsRefusedForItsLoadNotFoundAsAStall) {
  const m::Chain chain = m::load_default_arm(3);
  const k::ChainKinematics kin(chain);
  auto solver = plan::make_ik_solver("fast", kin);
  // The arm held out level: the first pitch joint carries the whole chain
  // at arm's length, past its limit.
  Eigen::VectorXd out = Eigen::VectorXd::Zero(9);
  out[0] = 80 * M_PI / 180;
  ASSERT_GT(gravity_torque_ratio(kin, chain, out), 1.0);
  std::string why;
  const auto p = plan_reach_path(kin, chain, *solver, kin.end_dock(out), Eigen::VectorXd::Zero(9),
                                 ReachPathOptions{}, &why);
  ASSERT_FALSE(p.has_value());
  EXPECT_NE(why.find("torque limit"), std::string::npos) << why;
  // Without the margin check (a limit nothing reaches) the same pose plans.
  ReachPathOptions lax;
  lax.torque_margin = 100;
  lax.floor_margin_m = 10;
  lax.bar_clearance_m = -10;
  EXPECT_TRUE(
      plan_reach_path(kin, chain, *solver, kin.end_dock(out), Eigen::VectorXd::Zero(9), lax, &why)
          .has_value())
      << why;
}

TEST(ReachPath, EveryPlannedMoveKeepsItsLimits) {
  const m::Chain chain = m::load_default_arm(3);
  const k::ChainKinematics kin(chain);
  auto solver = plan::make_ik_solver("fast", kin);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-0.9, 0.9);
  const ReachPathOptions o;
  int planned = 0;
  for (int trial = 0; trial < 12; ++trial) {
    Eigen::VectorXd q0(9), q1(9);
    for (int i = 0; i < 9; ++i) {
      q0[i] = u(rng);
      q1[i] = u(rng);
    }
    std::string why;
    const auto p = plan_reach_path(kin, chain, *solver, kin.end_dock(q1), q0, o, &why);
    if (!p) continue;
    ++planned;
    const double floor_z = box_z_range(kin, chain, q0).x() - o.floor_margin_m;
    const double top = std::max(-o.bar_clearance_m, box_z_range(kin, chain, q0, 1).y());
    for (const auto& w : p->waypoints) {
      EXPECT_LE(gravity_torque_ratio(kin, chain, w), o.torque_margin);
      EXPECT_GE(box_z_range(kin, chain, w).x(), floor_z);
      EXPECT_LE(box_z_range(kin, chain, w, 1).y(), top);
      EXPECT_TRUE(kin.within_limits(w, 1e-9));
    }
    EXPECT_EQ(p->waypoints.back(), p->goal);
    EXPECT_LT((kin.end_dock(p->goal).translation() - kin.end_dock(q1).translation()).norm(),
              o.max_position_error_m);
  }
  EXPECT_GT(planned, 0);
}

// dock_and_aggregate.yaml's reach pose (arm-base frame).
Eigen::Isometry3d mission_reach() {
  Eigen::Isometry3d reach = Eigen::Isometry3d::Identity();
  reach.translation() = Eigen::Vector3d(0.0, 0.2, -0.37);
  reach.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return reach;
}

// The move the aggregate node made before it planned with the longer chain
// (and now proposes first): a Cartesian line of the end dock from the
// current joints, else a joint-space line to the fast solver's goal.
std::vector<Eigen::VectorXd> unplanned_move(const k::ChainKinematics& kin,
                                            const Eigen::VectorXd& q0) {
  auto solver = plan::make_ik_solver("fast", kin);
  const Eigen::VectorXd goal = solver->solve(mission_reach(), q0).q;
  const Eigen::Isometry3d from = kin.end_dock(q0);
  const int steps = std::max(
      4, static_cast<int>(
             std::ceil((from.translation() - mission_reach().translation()).norm() / 0.01)));
  auto follow = make_tracking_solver(kin);
  std::vector<Eigen::VectorXd> out;
  Eigen::VectorXd qq = q0;
  std::string why;
  if (!cartesian_segment(*follow, from, mission_reach(), steps, qq, out, 0.01, 5 * M_PI / 180, 0.6,
                         &why)) {
    out.clear();
    for (int i = 1; i <= 50; ++i) out.push_back(q0 + (goal - q0) * (i / 50.0));
  }
  return out;
}

// The joints at the start of aggregate's reach in runs that stalled there
// (dock_and_aggregate.yaml, hardware_like, table1.yaml with jitter
// {position_m: 0.012, yaw_deg: 6, rig_start_deg: 2.5}; from their
// telemetry.csv): the unplanned move loaded the first pitch joint to its
// limit on C-3 front (joint 0 stalled at 95 % of 2.5 N m of static load)
// and rose to the bar on C-3 left; the planner refuses it and finds a move
// that keeps every waypoint within the limits.
TEST(ReachPath, JitteredSeedsThatStalledPlanWithinTheLoad) {
  const m::Chain chain = m::load_default_arm(3);
  const k::ChainKinematics kin(chain);
  auto solver = plan::make_ik_solver("fast", kin);
  struct Case {
    const char* name;
    Eigen::VectorXd q0;
  };
  Eigen::VectorXd front(9), left(9);
  front << 0.92002, 0.35277, -1.56607, 0.06719, 2.36645, -0.11780, -0.00055, 0,
      0;                                                                    // C-3 front 20501
  left << 1.01367, 0.06222, -1.56660, -0.04699, 1.53717, 0.05824, 0, 0, 0;  // C-3 left 20602
  ReachPathOptions o;
  o.first_carried_module = 2;  // as the aggregate node plans it
  for (const Case& c : {Case{"C-3 front 20501", front}, Case{"C-3 left 20602", left}}) {
    SCOPED_TRACE(c.name);
    const std::vector<Eigen::VectorXd> unplanned = unplanned_move(kin, c.q0);
    std::string why;
    const auto p = plan_reach_path(kin, chain, *solver, mission_reach(), c.q0, o, &why, unplanned);
    ASSERT_TRUE(p.has_value()) << why;
    EXPECT_FALSE(p->proposed);
    EXPECT_LE(p->worst_torque_ratio, o.torque_margin);
    for (const auto& w : p->waypoints)
      EXPECT_LE(gravity_torque_ratio(kin, chain, w), o.torque_margin);
    // No roll at its +-pi wrap at the goal (the encoder would wrap, the
    // follower chase 2 pi: what the first planned move of 20602 did).
    for (int j : {1, 4, 7}) EXPECT_LT(std::abs(p->goal[j]), M_PI - o.wrap_margin_rad + 1e-9);
  }
}

// The third module carried in (a 2-module arm's aggregation): the pitch
// joints either side of the latched docks (5 and 6) turned past about 27 deg
// press one module's dock plate into the other module's body.
TEST(ReachPath, CarriedModuleMeetsTheArmPastTheLatchJointsFreeTurn) {
  const m::Chain chain = m::load_default_arm(3);
  const k::ChainKinematics kin(chain);
  for (int j : {5, 6})
    for (double sign : {1.0, -1.0}) {
      Eigen::VectorXd q = Eigen::VectorXd::Zero(9);
      q[j] = sign * 20 * M_PI / 180;
      EXPECT_EQ(carried_module_contacts(kin, chain, q, 2, 0.0), 0) << j;
      q[j] = sign * 32 * M_PI / 180;
      EXPECT_GT(carried_module_contacts(kin, chain, q, 2, 0.0), 0) << j;
      // The arm's own modules are not counted against each other.
      EXPECT_EQ(carried_module_contacts(kin, chain, q, 3, 0.0), 0) << j;
    }
}

// The joints at the start of the reach in runs that stalled with the
// carried module against the arm (dock_and_aggregate.yaml on table1_jitter.yaml,
// from telemetry.csv): C-3 left 20601 ideal (the searched goal's line took
// joints 5 and 6 to 30 deg, where they were held) and C-2 right 20302
// hardware_like (joint 5 started at -24 deg and the Cartesian move turned it
// further). Planned with the carried module, no waypoint turns a latch
// joint beyond its free turn or further than it started, or adds a contact.
TEST(ReachPath, JitteredSeedsThatPressedTheCarriedModuleKeepItClear) {
  const m::Chain chain = m::load_default_arm(3);
  const k::ChainKinematics kin(chain);
  auto solver = plan::make_ik_solver("fast", kin);
  Eigen::VectorXd left(9), right(9);
  left << 0.99663, -0.03637, -1.57045, -0.04576, -1.43450, 0.07811, 0, 0, 0;   // C-3 left 20601
  right << -0.84046, 0.03233, 1.56598, -0.00737, -0.00892, -0.42344, 0, 0, 0;  // C-2 right 20302
  const double free_rad = 27 * M_PI / 180;
  for (const auto& [name, q0] :
       {std::pair{"C-3 left 20601", left}, std::pair{"C-2 right 20302", right}}) {
    SCOPED_TRACE(name);
    const std::vector<Eigen::VectorXd> unplanned = unplanned_move(kin, q0);
    ReachPathOptions o;
    // Without the carried module's boxes the planner's move presses it
    // into the arm (what the runs did).
    std::string why;
    const auto blind =
        plan_reach_path(kin, chain, *solver, mission_reach(), q0, o, &why, unplanned);
    ASSERT_TRUE(blind.has_value()) << why;
    double worst_blind = 0;
    for (const auto& w : blind->waypoints)
      worst_blind = std::max({worst_blind, std::abs(w[5]), std::abs(w[6])});
    EXPECT_GT(worst_blind, free_rad);
    o.first_carried_module = 2;
    const auto p = plan_reach_path(kin, chain, *solver, mission_reach(), q0, o, &why, unplanned);
    ASSERT_TRUE(p.has_value()) << why;
    const int start_contacts = carried_module_contacts(kin, chain, q0, 2, o.self_clearance_m);
    for (const auto& w : p->waypoints) {
      for (int j : {5, 6}) EXPECT_LE(std::abs(w[j]), std::max(free_rad, std::abs(q0[j])) + 1e-9);
      EXPECT_LE(carried_module_contacts(kin, chain, w, 2, o.self_clearance_m), start_contacts);
      EXPECT_LE(gravity_torque_ratio(kin, chain, w), o.torque_margin);
    }
    EXPECT_LT((kin.end_dock(p->goal).translation() - mission_reach().translation()).norm(),
              o.max_position_error_m);
  }
}

}  // namespace
}  // namespace dock6d::skills::docking
