// Forward kinematics and the geometric Jacobian of a module chain.
//
// Easiest path:
//   ChainKinematics kin(chain);                 // precomputes, once per chain
//   Pose dock = kin.end_dock(q);                 // end dock in the arm-base frame
//   kin.end_dock_with_jacobian(q, dock, J);      // J is 6 x dof, preallocated
//
// All poses are in the arm-base frame (the frame chain.base_mount is given
// in). Joint vectors are in chain order (module 0's joints first). The
// model is const: a ChainKinematics is built from a Chain and never changes;
// rebuild it when the chain grows (aggregation).
//
// Speed: construction flattens the chain into one fixed transform per joint
// with every joint turned into a rotation about its local z (the joint axis
// folded into the fixed transforms), so one FK step is a 3x3 product, a
// column mix and a translation. end_dock(), frame(), end_dock_with_jacobian()
// and jacobian(q, J) do not allocate.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "world/model/chain.hpp"

namespace dock6d::world::kinematics {

using Pose = Eigen::Isometry3d;
using Matrix6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;

// A frame fixed on the chain: `offset` in the canonical frame of joint
// `joint` (after its rotation), or in the arm-base frame when joint == -1.
struct FrameRef {
  int joint = -1;
  Pose offset = Pose::Identity();
};

// One flattened step of the chain: C_k = C_{k-1} * [rot | trans] * Rz(q_k),
// C_{-1} = identity (the arm base). Exposed for batch evaluators (PSO).
struct JointStep {
  Eigen::Matrix3d rot;
  Eigen::Vector3d trans;
};

class ChainKinematics {
 public:
  // Throws std::invalid_argument if the chain is not valid (reason inside).
  explicit ChainKinematics(const model::Chain& chain);

  int dof() const { return static_cast<int>(steps_.size()); }
  int module_count() const { return static_cast<int>(module_first_joint_.size()); }
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }
  const Eigen::VectorXd& max_speed() const { return max_speed_; }
  Eigen::VectorXd mid_limits() const { return 0.5 * (lower_ + upper_); }
  // True when every q_i is in [lower_i - tol, upper_i + tol] (and finite).
  bool within_limits(const Eigen::Ref<const Eigen::VectorXd>& q, double tol = 0.0) const;
  Eigen::VectorXd clamped(const Eigen::Ref<const Eigen::VectorXd>& q) const;

  // --- Frames on the chain ---
  FrameRef end_dock_ref() const { return end_dock_; }
  FrameRef camera_ref() const { return camera_; }
  // Frame of joint k (its frame in the model: origin then rotation by q_k).
  FrameRef joint_ref(int k) const;
  // Dock A / dock B frame of module m.
  FrameRef dock_a_ref(int m) const;
  FrameRef dock_b_ref(int m) const;
  // Frame of link l of module m (model::LinkSpec: links[0] on dock A,
  // links[l] on joint l-1 of the module).
  FrameRef link_ref(int m, int l) const;
  // Index of module m's first joint in the joint vector.
  int module_first_joint(int m) const { return module_first_joint_[m]; }

  // --- Forward kinematics (no allocation) ---
  Pose frame(const Eigen::Ref<const Eigen::VectorXd>& q, const FrameRef& f) const;
  Pose end_dock(const Eigen::Ref<const Eigen::VectorXd>& q) const { return frame(q, end_dock_); }
  Pose camera(const Eigen::Ref<const Eigen::VectorXd>& q) const { return frame(q, camera_); }
  // Many frames from one pass (allocates `out` once if it is too small).
  void frames(const Eigen::Ref<const Eigen::VectorXd>& q, const std::vector<FrameRef>& refs,
              std::vector<Pose>& out) const;
  // The frame of every link of every module, modules in order, links in
  // module order (what the sim needs to place its bodies).
  std::vector<FrameRef> all_link_refs() const;

  // --- Geometric Jacobian ---
  // J (6 x dof) maps joint speeds to the twist of frame `at` at its origin,
  // in the arm-base frame: rows 0-2 linear velocity, rows 3-5 angular
  // velocity. Joints after `at` have zero columns. J must be 6 x dof.
  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& q, const FrameRef& at,
                Eigen::Ref<Matrix6X> j) const;
  Matrix6X jacobian(const Eigen::Ref<const Eigen::VectorXd>& q) const;
  // End-dock pose and its Jacobian in one pass.
  void end_dock_with_jacobian(const Eigen::Ref<const Eigen::VectorXd>& q, Pose& pose,
                              Eigen::Ref<Matrix6X> j) const;

  // Flattened model for batch evaluators: C_k as in JointStep; the end dock
  // is C_{dof-1} * end_dock_ref().offset.
  const std::vector<JointStep>& steps() const { return steps_; }

 private:
  std::vector<JointStep> steps_;
  std::vector<Eigen::Matrix3d> axis_to_z_;  // P_k: joint frame = C_k * P_k^T
  std::vector<int> module_first_joint_;
  std::vector<FrameRef> dock_a_, dock_b_;
  Eigen::VectorXd lower_, upper_, max_speed_;
  FrameRef end_dock_, camera_;
};

}  // namespace dock6d::world::kinematics
