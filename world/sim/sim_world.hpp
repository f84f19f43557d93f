// The ODE world of the paper's apparatus (DESIGN.md section 1): a bar on a
// vertical pivot with Coulomb, viscous and angle-dependent friction, system
// A with its reaction wheel, the arm B built from the module chain with
// position servos, target C on the table or a wedge, SINGO docks with a
// capture envelope, and the arm camera rendered with OpenCV.
//
// It implements both the Robot interface (what skills may use) and
// GroundTruth (evaluator and tests only). Easiest path:
//
//   WorldOptions opt = load_world_options("missions/worlds/default.yaml");
//   opt.target.position_m = {0.5, 0.02, 0};      // scenario overrides
//   opt.noise = noise_profile(opt, "hardware_like");
//   opt.seed = 7;
//   std::unique_ptr<SimWorld> world = SimWorld::create(opt);
//   world->command_wheel_speed(10);  world->wait(2.0);
//
// Deterministic: the same options (seed included) and the same calls give
// the same trajectory, bit for bit. One world may be stepped by one thread
// at a time; worlds in different threads are independent.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "world/ground_truth.hpp"
#include "world/robot.hpp"
#include "world/sim/scene.hpp"
#include "world/sim/world_options.hpp"

namespace dock6d::world::sim {

class SimWorld final : public Robot, public GroundTruth {
 public:
  // Builds the world. Throws WorldFileError if the options are inconsistent
  // (e.g. an empty chain, a joint count that does not match).
  static std::unique_ptr<SimWorld> create(const WorldOptions& options);
  ~SimWorld() override;
  SimWorld(const SimWorld&) = delete;
  SimWorld& operator=(const SimWorld&) = delete;

  // --- Robot ---
  double now() const override;
  void wait(double dt_s) override;  // steps physics in fixed steps
  Eigen::VectorXd joint_positions() const override;
  void command_joints(const Eigen::VectorXd& target_rad, double max_speed_rad_s) override;
  void command_joints_at(const Eigen::VectorXd& target_rad,
                         const Eigen::VectorXd& max_speed_rad_s) override;
  double wheel_speed() const override;
  void command_wheel_speed(double rad_s) override;
  std::optional<CameraFrame> camera_frame() override;
  CameraIntrinsics camera_intrinsics() const override;
  void command_latch(bool latch) override;
  DockStatus dock_status() const override;
  const model::Chain& chain() const override;
  bool aggregate_latched_module(std::string* why_not) override;
  RigInfo rig() const override;

  // --- GroundTruth ---
  TruthSnapshot truth() const override;
  BuildTruth build_truth() const override;

  // --- for tools and tests (not part of Robot) ---
  const WorldOptions& options() const;
  void step();  // one physics step
  std::uint64_t step_count() const;
  Eigen::VectorXd true_joint_positions() const;
  // Angular momentum of everything about the pivot axis (kg m^2/s) and the
  // moment of inertia of the rig with everything on it about that axis.
  double angular_momentum_about_pivot() const;
  double inertia_about_pivot() const;
  double wheel_spin_inertia() const;  // the dumbbell about its own axis
  // True camera intrinsics (the nominal ones may differ under noise).
  CameraIntrinsics true_camera_intrinsics() const;
  // Visible geometry now (for rendering, video and tests).
  Scene scene() const;
  // Renders the camera view now from the true pose, without sensor noise.
  cv::Mat render_camera_ideal() const;
  // Adds a force (N, table frame) at a point of the target (table frame)
  // for the next step only.
  void push_target(const Eigen::Vector3d& force_n, const Eigen::Vector3d& point_in_table);
  // Adds a torque (N m) about the pivot axis (its + direction) for the next
  // step only: torque * step_s is an angular impulse on the rig.
  void push_rig(double torque_nm);
  // The share of an arm joint's servo torque (1: all of it; 0: limp). A joint
  // index outside the arm is ignored.
  void set_joint_torque_scale(int joint, double scale);
  // Pivot friction at an angle (N m, static), including valleys and noise.
  double pivot_static_friction_at(double rig_angle_rad) const;

 private:
  struct Impl;
  explicit SimWorld(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// The tag frame (AprilTag's: x right, y down, z into the face) and the marker
// square in the target's dock A frame (the upward dock), as placed by the
// world. Skills that need it take it from the world file's target_module.
Eigen::Isometry3d tag_in_target_dock(const TargetModuleOptions& target);
Eigen::Isometry3d marker_in_target_dock(const TargetModuleOptions& target);

}  // namespace dock6d::world::sim
