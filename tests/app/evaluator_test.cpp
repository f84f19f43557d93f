// The evaluator judges from ground truth: docked, lifted clear, held.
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

}  // namespace
}  // namespace dock6d::tools
