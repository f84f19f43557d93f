// The robot as a calibration file describes it: the skills get the file's
// intrinsics, camera mount, connections and joint zero offsets (applied to
// readings and commands in opposite directions), the chain still grows by
// an aggregated module, and a file for another chain or camera is refused.
#include "app/calibrated_robot.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "calibration/calibration_error.hpp"
#include "calibration/dataset.hpp"
#include "tests/support/dock6d_cli.hpp"
#include "world/model/chain_io.hpp"

namespace dock6d::tools {
namespace {

namespace fs = std::filesystem;
using Pose = Eigen::Isometry3d;
constexpr double kDeg = M_PI / 180;

// An arm whose encoders read what the test sets and which records the last
// command; aggregation appends a copy of its last module.
class FakeArm final : public world::Robot {
 public:
  world::model::Chain chain_ =
      world::model::load_chain(world::model::default_data_path("arm_2modules.yaml"));
  Eigen::VectorXd encoders = Eigen::VectorXd::Zero(chain_.dof());
  Eigen::VectorXd commanded, commanded_at, speeds;
  double now() const override { return 0; }
  void wait(double) override {}
  Eigen::VectorXd joint_positions() const override { return encoders; }
  void command_joints(const Eigen::VectorXd& q, double) override { commanded = q; }
  void command_joints_at(const Eigen::VectorXd& q, const Eigen::VectorXd& s) override {
    commanded_at = q;
    speeds = s;
  }
  double wheel_speed() const override { return 0; }
  void command_wheel_speed(double) override {}
  std::optional<world::CameraFrame> camera_frame() override { return std::nullopt; }
  world::CameraIntrinsics camera_intrinsics() const override {
    return {.width_px = 640,
            .height_px = 480,
            .fx = 500,
            .fy = 500,
            .cx = 319.5,
            .cy = 239.5,
            .distortion = {}};
  }
  void command_latch(bool) override {}
  world::DockStatus dock_status() const override { return {}; }
  const world::model::Chain& chain() const override { return chain_; }
  bool aggregate_latched_module(std::string*) override {
    chain_.camera_module = chain_.camera_module_index();
    chain_.append(chain_.modules.back(), world::model::mated_connection(M_PI / 2));
    encoders = Eigen::VectorXd::Zero(chain_.dof());
    return true;
  }
};

Pose turned(const Pose& p, double angle_rad, const Eigen::Vector3d& axis, double dx_m) {
  Pose e = Pose::Identity();
  e.linear() = Eigen::AngleAxisd(angle_rad, axis.normalized()).toRotationMatrix();
  e.translation() = Eigen::Vector3d(dx_m, 0, 0);
  return p * e;
}

std::string numbers(const Pose& p) {
  const auto m = calibration::to_row_major(p);
  return calibration::yaml_numbers(m.data(), 16);
}

struct ChainFile {
  std::string name = "arm_2modules";
  int dof = 6, modules = 2, width = 640;
  Eigen::VectorXd offsets = Eigen::VectorXd::Zero(6);
  Pose ee_T_camera = Pose::Identity();
  Pose connection = Pose::Identity();
};

// A chain calibration.yaml (calibration/README.md's format).
fs::path write_chain_file(const std::string& name, const ChainFile& c) {
  const fs::path p = testing::scratch_path("calibrated_robot", name + ".yaml");
  std::ofstream out(p);
  out << "kind: chain\nrms_px: 0.2\n"
      << "ee_T_camera: " << numbers(c.ee_T_camera) << "\n"
      << "base_T_board: " << numbers(Pose::Identity()) << "\n"
      << "intrinsics: {width: " << c.width
      << ", height: 480, fx: 510.5, fy: 509.5, cx: 322.25, cy: 236.75, distortion: [-0.081, "
         "0.002, 0, 0, 0]}\n"
      << "chain: {name: " << c.name << ", dof: " << c.dof << ", modules: " << c.modules << "}\n"
      << "joint_names: [a, b, c, d, e, f]\n"
      << "joint_offsets_rad: " << calibration::yaml_numbers(c.offsets.data(), c.dof) << "\n"
      << "connections:\n";
  for (int m = 1; m < c.modules; ++m)
    out << "  - {module: " << m << ", matrix: " << numbers(c.connection) << "}\n";
  return p;
}

struct Calibrated : ::testing::Test {
  FakeArm arm;
  ChainFile file;
  Calibrated() {
    file.offsets << 0.01, -0.02, 0.03, 0, 0.015, -0.005;
    file.ee_T_camera = turned(arm.chain_.camera_in_end_dock, 1.2 * kDeg, {1, 2, 0}, 0.003);
    file.connection = turned(arm.chain_.connections[1], 0.4 * kDeg, {0, 1, 1}, 0.0005);
  }
  CalibratedRobot make(const std::string& name) {
    const fs::path p = write_chain_file(name, file);
    return CalibratedRobot(arm, load_robot_calibration(p.string(), arm));
  }
};

TEST_F(Calibrated, ReadingsAddTheOffsetAndCommandsTakeItOff) {
  CalibratedRobot robot = make("offsets");
  arm.encoders << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
  const Eigen::VectorXd q = robot.joint_positions();
  EXPECT_TRUE(q.isApprox(arm.encoders + file.offsets, 1e-12)) << q.transpose();
  // Holding where the arm is commands exactly what the encoders read.
  robot.command_joints(q, 0.3);
  EXPECT_TRUE(arm.commanded.isApprox(arm.encoders, 1e-12)) << arm.commanded.transpose();
  const Eigen::VectorXd target = Eigen::VectorXd::Constant(6, 0.25);
  const Eigen::VectorXd speeds = Eigen::VectorXd::Constant(6, 0.4);
  robot.command_joints_at(target, speeds);
  EXPECT_TRUE(arm.commanded_at.isApprox(target - file.offsets, 1e-12));
  EXPECT_TRUE(arm.speeds.isApprox(speeds));
}

TEST_F(Calibrated, IntrinsicsAndChainAreTheFilesWithTheRestOfTheRobotsChain) {
  CalibratedRobot robot = make("chain");
  const world::CameraIntrinsics k = robot.camera_intrinsics();
  EXPECT_DOUBLE_EQ(k.fx, 510.5);
  EXPECT_DOUBLE_EQ(k.cy, 236.75);
  ASSERT_EQ(k.distortion.size(), 5u);
  EXPECT_DOUBLE_EQ(k.distortion[0], -0.081);  // the tag detector undistorts with it
  const world::model::Chain& c = robot.chain();
  EXPECT_TRUE(c.camera_in_end_dock.isApprox(file.ee_T_camera, 1e-9));
  EXPECT_FALSE(c.camera_in_end_dock.isApprox(arm.chain_.camera_in_end_dock, 1e-6));
  EXPECT_TRUE(c.connections[1].isApprox(file.connection, 1e-9));
  EXPECT_TRUE(c.base_mount.isApprox(arm.chain_.base_mount));
  EXPECT_EQ(c.dof(), 6);
}

TEST_F(Calibrated, AnAggregatedModuleGrowsTheChainWithItsNominalConnection) {
  CalibratedRobot robot = make("growth");
  ASSERT_EQ(robot.chain().modules.size(), 2u);
  std::string why;
  ASSERT_TRUE(robot.aggregate_latched_module(&why)) << why;
  const world::model::Chain& c = robot.chain();
  ASSERT_EQ(c.modules.size(), 3u);
  EXPECT_EQ(c.dof(), 9);
  EXPECT_TRUE(c.connections[1].isApprox(file.connection, 1e-9));      // still calibrated
  EXPECT_TRUE(c.connections[2].isApprox(arm.chain_.connections[2]));  // nominal: no calibration
  EXPECT_EQ(c.camera_module, 1);  // the camera stays on the arm's own end module
  EXPECT_TRUE(c.camera_in_end_dock.isApprox(file.ee_T_camera, 1e-9));
  const Eigen::VectorXd o = robot.joint_offsets_rad();
  ASSERT_EQ(o.size(), 9);
  EXPECT_TRUE(o.head(6).isApprox(file.offsets));
  EXPECT_TRUE(o.tail(3).isZero());
  arm.encoders.setConstant(0.1);
  EXPECT_EQ(robot.joint_positions().size(), 9);
  EXPECT_DOUBLE_EQ(robot.joint_positions()[7], 0.1);
  robot.command_joints(Eigen::VectorXd::Constant(9, 0.2), 0.3);
  EXPECT_DOUBLE_EQ(arm.commanded[2], 0.2 - file.offsets[2]);
  EXPECT_DOUBLE_EQ(arm.commanded[8], 0.2);
}

TEST_F(Calibrated, AFileForAnotherChainIsRefusedWithItsName) {
  file.name = "arm_3modules";
  file.dof = 9;
  file.modules = 3;
  file.offsets = Eigen::VectorXd::Zero(9);
  const fs::path p = write_chain_file("other_chain", file);
  try {
    load_robot_calibration(p.string(), arm);
    FAIL() << "a calibration of another chain was accepted";
  } catch (const calibration::DataError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(p.string() + ":", 0), 0u) << what;
    EXPECT_NE(what.find("written for chain 'arm_3modules' with 9 joints"), std::string::npos)
        << what;
  }
}

TEST_F(Calibrated, IntrinsicsForAnotherImageSizeAreRefused) {
  file.width = 800;
  const fs::path p = write_chain_file("other_camera", file);
  try {
    load_robot_calibration(p.string(), arm);
    FAIL() << "intrinsics for 800x480 images were accepted for a 640x480 camera";
  } catch (const calibration::DataError& e) {
    EXPECT_NE(std::string(e.what()).find("800x480"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace dock6d::tools
