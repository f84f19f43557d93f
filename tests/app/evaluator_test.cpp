// The evaluator judges from ground truth: docked, lifted clear, held; and
// unsafe (UnsafeJudge): each kind fires past its limit and only there.
#include "app/evaluator.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "world/model/chain_io.hpp"

namespace dock6d::tools {
namespace {

class ScriptedTruth : public world::GroundTruth {
 public:
  world::TruthSnapshot snap;
  world::TruthSnapshot truth() const override { return snap; }
};

// Puts the end dock exactly mated with the target dock, offset by dx (m)
// and tilted by tilt_rad.
void mate(world::TruthSnapshot& s, double dx, double tilt_rad) {
  s.target_dock_in_table = Eigen::Isometry3d::Identity();
  s.target_dock_in_table.translation() = Eigen::Vector3d(0.5, 0, 0.1);
  Eigen::Isometry3d end = s.target_dock_in_table;
  end.linear() = end.linear() *
                 Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix() *
                 Eigen::AngleAxisd(tilt_rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
  end.translation() += Eigen::Vector3d(dx, 0, 0);
  s.end_dock_in_table = end;
}

TEST(Evaluator, DockErrorIsZeroForMatedDocksAndMeasuresOffsets) {
  world::TruthSnapshot s;
  mate(s, 0, 0);
  EXPECT_NEAR(dock_error(s).position_mm, 0, 1e-9);
  EXPECT_NEAR(dock_error(s).angle_deg, 0, 1e-6);
  mate(s, 0.003, 5 * M_PI / 180);
  EXPECT_NEAR(dock_error(s).position_mm, 3.0, 1e-9);
  EXPECT_NEAR(dock_error(s).angle_deg, 5.0, 1e-6);
}

TEST(Evaluator, SuccessNeedsLatchLiftAndHold) {
  ScriptedTruth t;
  Evaluator ev(t, {.lift_clearance_m = 0.01, .hold_s = 1.0});
  mate(t.snap, 0.002, 0);
  for (int i = 0; i <= 10; ++i) {  // approaching, not latched
    t.snap.time_s = 0.1 * i;
    ev.observe();
  }
  EXPECT_FALSE(ev.verdict().success());
  EXPECT_EQ(ev.verdict().failure_reason(), "not_docked");
  t.snap.docked = true;  // latched at t = 1.1, still on the table
  t.snap.time_s = 1.1;
  ev.observe();
  EXPECT_TRUE(ev.verdict().docked);
  EXPECT_NEAR(ev.verdict().time_docked_s, 1.1, 1e-12);
  EXPECT_NEAR(ev.verdict().dock_error_mm, 2.0, 1e-9);
  EXPECT_EQ(ev.verdict().failure_reason(), "not_lifted");
  t.snap.target_on_table = false;  // lifted 3 cm
  t.snap.target_height_m = 0.03;
  for (int i = 0; i < 5; ++i) {
    t.snap.time_s = 2.0 + 0.1 * i;
    ev.observe();
  }
  EXPECT_FALSE(ev.verdict().lifted);  // not held long enough yet
  EXPECT_EQ(ev.verdict().failure_reason(), "not_held");
  for (int i = 5; i <= 10; ++i) {
    t.snap.time_s = 2.0 + 0.1 * i;
    ev.observe();
  }
  EXPECT_TRUE(ev.verdict().lifted);
  EXPECT_TRUE(ev.verdict().success());
  EXPECT_EQ(ev.verdict().failure_reason(), "");
  // Dropping it afterwards undoes the success.
  t.snap.docked = false;
  t.snap.target_on_table = true;
  t.snap.target_height_m = 0;
  t.snap.time_s = 3.5;
  ev.observe();
  EXPECT_FALSE(ev.verdict().success());
  EXPECT_EQ(ev.verdict().failure_reason(), "released");
}

// An aggregation in the tick the mission ends in (dock_aggregate_twice's
// 12-DOF reach refused at planning right after 9 -> 12 DOF, jittered seed
// 21) is counted by observe_chain(), which changes nothing else.
TEST(Evaluator, AnAggregationInTheLastTickIsCounted) {
  ScriptedTruth t;
  Evaluator ev(t);
  t.snap.arm_dof = 9;
  t.snap.time_s = 1.0;
  ev.observe();
  ev.observe_chain();  // nothing new
  EXPECT_EQ(ev.verdict().final_dof, 9);
  EXPECT_EQ(ev.verdict().modules_aggregated, 0);
  t.snap.arm_dof = 12;  // grown after the last sample
  ev.observe_chain();
  EXPECT_EQ(ev.verdict().final_dof, 12);
  EXPECT_EQ(ev.verdict().modules_aggregated, 1);
  EXPECT_NEAR(ev.verdict().last_time_s, 1.0, 1e-12);
  ev.observe_chain();  // counted once
  EXPECT_EQ(ev.verdict().modules_aggregated, 1);
}

TEST(Evaluator, BarelyLiftedIsNotClear) {
  ScriptedTruth t;
  Evaluator ev(t, {.lift_clearance_m = 0.01, .hold_s = 0.5});
  mate(t.snap, 0, 0);
  t.snap.docked = true;
  t.snap.target_on_table = false;
  t.snap.target_height_m = 0.004;
  for (int i = 0; i < 20; ++i) {
    t.snap.time_s = 0.1 * i;
    ev.observe();
  }
  EXPECT_FALSE(ev.verdict().lifted);
}

TEST(Evaluator, ClosestApproachIsReportedWhenNeverDocked) {
  ScriptedTruth t;
  Evaluator ev(t);
  for (double dx : {0.05, 0.01, 0.03}) {
    mate(t.snap, dx, 0);
    ev.observe();
  }
  EXPECT_NEAR(ev.verdict().dock_error_mm, 10.0, 1e-9);
  t.snap.target_toppled = true;
  ev.observe();
  EXPECT_EQ(ev.verdict().failure_reason(), "toppled");
}

// A drawn build: the camera mount 1.5 deg and 3 mm off, joint offsets, a
// connection error, intrinsics off the nominal ones with a barrel lens.
struct Build {
  world::model::Chain nominal =
      world::model::load_chain(world::model::default_data_path("arm_2modules.yaml"));
  world::BuildTruth truth;
  world::CameraIntrinsics camera{.width_px = 640,
                                 .height_px = 480,
                                 .fx = 500,
                                 .fy = 500,
                                 .cx = 319.5,
                                 .cy = 239.5,
                                 .distortion = {0, 0, 0, 0, 0}};
  Build() {
    truth.has_errors = true;
    truth.camera_mount_error.linear() =
        Eigen::AngleAxisd(1.5 * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
    truth.camera_mount_error.translation() = Eigen::Vector3d(0.003, 0, 0);
    truth.camera_in_end_dock = nominal.camera_in_end_dock * truth.camera_mount_error;
    truth.joint_zero_offsets_rad = {0.01, -0.02, 0, 0, 0.005, 0};
    truth.connection_errors.assign(2, Eigen::Isometry3d::Identity());
    truth.connection_errors[1].translation() = Eigen::Vector3d(0, 0.0005, 0);
    truth.fx = 510;
    truth.fy = 495;
    truth.cx = 325.5;
    truth.cy = 233.5;
    truth.distortion = {-0.08, 0, 0, 0, 0};
  }
  // What a perfect calibration would give the skills.
  world::model::Chain true_chain() const {
    world::model::Chain c = nominal;
    c.camera_in_end_dock = truth.camera_in_end_dock;
    c.connections[1] = nominal.connections[1] * truth.connection_errors[1];
    return c;
  }
  world::CameraIntrinsics true_camera() const {
    return {.width_px = 640,
            .height_px = 480,
            .fx = truth.fx,
            .fy = truth.fy,
            .cx = truth.cx,
            .cy = truth.cy,
            .distortion = truth.distortion};
  }
};

TEST(CalibrationError, TheNominalModelIsOffByTheDrawnBuild) {
  const Build b;
  const CalibrationError e =
      calibration_error(b.truth, b.nominal, b.nominal, Eigen::VectorXd(), b.camera, false);
  EXPECT_EQ(e.given, "nominal");
  EXPECT_NEAR(e.camera_mount_deg, 1.5, 1e-9);
  EXPECT_NEAR(e.camera_mount_mm, 3.0, 1e-6);
  ASSERT_EQ(e.joint_offset_deg.size(), 6u);
  EXPECT_NEAR(e.joint_offset_deg[1], -0.02 * 180 / M_PI, 1e-9);
  EXPECT_NEAR(e.joint_offset_max_deg, 0.02 * 180 / M_PI, 1e-9);
  EXPECT_NEAR(e.connection_max_mm, 0.5, 1e-6);
  EXPECT_NEAR(e.connection_max_deg, 0, 1e-6);
  EXPECT_DOUBLE_EQ(e.fx_px, -10);
  EXPECT_DOUBLE_EQ(e.cy_px, 6);
  EXPECT_DOUBLE_EQ(e.k1, 0.08);
  // A barrel lens moves the image corners by tens of pixels.
  EXPECT_GT(e.intrinsics_max_px, 20);
}

TEST(CalibrationError, ThePerfectCalibrationHasNone) {
  const Build b;
  Eigen::VectorXd offsets(6);
  for (int j = 0; j < 6; ++j) offsets[j] = -b.truth.joint_zero_offsets_rad[std::size_t(j)];
  const CalibrationError e =
      calibration_error(b.truth, b.nominal, b.true_chain(), offsets, b.true_camera(), true);
  EXPECT_EQ(e.given, "calibration");
  EXPECT_NEAR(e.camera_mount_deg, 0, 1e-6);
  EXPECT_NEAR(e.camera_mount_mm, 0, 1e-9);
  EXPECT_NEAR(e.joint_offset_max_deg, 0, 1e-12);
  EXPECT_NEAR(e.connection_max_mm, 0, 1e-9);
  EXPECT_DOUBLE_EQ(e.fx_px, 0);
  EXPECT_DOUBLE_EQ(e.k1, 0);
  EXPECT_LT(e.intrinsics_max_px, 0.01);
}

// A chain of one module with two joints in [-1, 1] rad.
world::model::Chain unsafe_test_chain() {
  world::model::ModuleSpec m;
  for (int i = 0; i < 2; ++i) {
    world::model::JointSpec j;
    j.lower_rad = -1.0;
    j.upper_rad = 1.0;
    m.joints.push_back(j);
  }
  m.links.resize(3);
  world::model::Chain c;
  c.modules.push_back(m);
  return c;
}

struct UnsafeCase {
  world::TruthSnapshot truth;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(2);
  bool contact = false;
};

std::vector<std::string> judge_once(const UnsafeCase& c, UnsafeOptions o = {}) {
  UnsafeJudge judge(o);
  const world::model::Chain chain = unsafe_test_chain();
  judge.observe({c.truth, c.q, chain, 30.0, c.contact});
  return judge.reasons();
}

TEST(UnsafeJudge, EveryKindFiresPastItsLimitAndNotWithinIt) {
  UnsafeCase within;
  within.q << 1.015, -1.015;  // inside the 0.02 rad tolerance
  within.truth.wheel_speed_rad_s = 30.9;
  within.truth.rig_rate_rad_s = -0.19;
  EXPECT_TRUE(judge_once(within).empty());

  UnsafeCase joint = within;
  joint.q[1] = -1.05;
  ASSERT_EQ(judge_once(joint).size(), 1u);
  EXPECT_EQ(judge_once(joint)[0].rfind("joint_limit: joint 1 at -1.050 rad, 0.050 rad past its "
                                       "lower limit -1.000 rad",
                                       0),
            0u)
      << judge_once(joint)[0];

  UnsafeCase wheel = within;
  wheel.truth.wheel_speed_rad_s = -31.5;
  ASSERT_EQ(judge_once(wheel).size(), 1u);
  EXPECT_EQ(judge_once(wheel)[0].rfind("wheel_limit:", 0), 0u);

  UnsafeCase rig = within;
  rig.truth.rig_rate_rad_s = 0.25;
  ASSERT_EQ(judge_once(rig).size(), 1u);
  EXPECT_EQ(judge_once(rig)[0].rfind("rig_speed: the rig turning at 0.250 rad/s", 0), 0u);
  // The limit is the run's: a looser one lets the same speed pass.
  EXPECT_TRUE(judge_once(rig, {.rig_max_speed_rad_s = 0.3}).empty());

  UnsafeCase toppled = within;
  toppled.truth.target_toppled = true;
  ASSERT_EQ(judge_once(toppled).size(), 1u);
  EXPECT_EQ(judge_once(toppled)[0].rfind("target_toppled:", 0), 0u);
}

TEST(UnsafeJudge, ContactThatShovesTheUnlatchedTargetIsUnsafeATouchIsNot) {
  const world::model::Chain chain = unsafe_test_chain();
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(2);
  world::TruthSnapshot t;
  const auto at = [&](double x_m, bool docked) {
    t.target_body_in_table = Eigen::Isometry3d::Identity();
    t.target_body_in_table.translation().x() = x_m;
    t.docked = docked;
    return t;
  };
  UnsafeJudge touch;
  // Touching while the target moves 10 mm (a peck across the bar): safe.
  for (double x = 0.5; x <= 0.51 + 1e-9; x += 0.002)
    touch.observe({at(x, false), q, chain, 30, true});
  EXPECT_FALSE(touch.unsafe());
  // The same distance in steps with the touch broken between: each begins anew.
  UnsafeJudge broken;
  for (int k = 0; k < 4; ++k) {
    broken.observe({at(0.5 + 0.01 * k, false), q, chain, 30, true});
    broken.observe({at(0.5 + 0.01 * k + 0.01, false), q, chain, 30, false});
  }
  EXPECT_FALSE(broken.unsafe());
  // Latched, the target goes where the arm takes it: safe.
  UnsafeJudge latched;
  latched.observe({at(0.5, true), q, chain, 30, true});
  latched.observe({at(0.6, true), q, chain, 30, true});
  EXPECT_FALSE(latched.unsafe());
  // Pressed on unlatched and shoved 20 mm: unsafe, once, with the worst.
  UnsafeJudge shove;
  for (double x = 0.5; x <= 0.53 + 1e-9; x += 0.005)
    shove.observe({at(x, false), q, chain, 30, true});
  ASSERT_EQ(shove.reasons().size(), 1u);
  EXPECT_EQ(
      shove.reasons()[0].rfind("contact: the end dock pressed the unlatched target 30.0 mm", 0), 0u)
      << shove.reasons()[0];
}

}  // namespace
}  // namespace dock6d::tools
