// The model of a modular arm: SuperBot-style modules joined dock to dock.
// This is the const description (Drake/Pinocchio style: model apart from
// state); joint angles live outside it. The ODE world builds its bodies
// from the same description, and the kinematics in world/kinematics/ work
// on it. Loaded from YAML by world/model/chain_io.hpp; defaults live in
// world/data/*.yaml, not in code.
//
// Frames: every dock frame has its origin at the centre of the dock face
// and z pointing out of the face (the dock normal). Two mated docks face
// each other: their z axes are opposite.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace dock6d::world::model {

using Pose = Eigen::Isometry3d;

enum class JointKind { kPitch, kRoll };

// One revolute joint of a module.
struct JointSpec {
  std::string name;
  JointKind kind = JointKind::kPitch;
  Pose origin = Pose::Identity();  // joint frame in the frame before it
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();  // unit, in the joint frame
  double lower_rad = -1.57;
  double upper_rad = 1.57;
  double max_speed_rad_s = 1.0;
  double max_torque_nm = 2.0;
};

// One rigid part of a module: links[0] is fixed to dock A, links[i] moves
// with joints[i-1]. Its frame is the frame of the joint before it (dock A's
// frame for links[0]).
struct LinkSpec {
  std::string name;
  Eigen::Vector3d box_size_m = Eigen::Vector3d::Zero();  // collision box
  Pose box_center = Pose::Identity();                    // in the link frame
  double mass_kg = 0;
  Eigen::Vector3d com = Eigen::Vector3d::Zero();           // in the link frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();       // about com, link axes
};

// One module: dock A -> links[0] -> joints[0] -> links[1] -> ... -> dock B.
struct ModuleSpec {
  std::string name;
  std::vector<JointSpec> joints;  // pitch, roll, pitch for SuperBot
  std::vector<LinkSpec> links;    // joints.size() + 1
  // Dock B's frame in the last joint's frame.
  Pose dock_b = Pose::Identity();
  int dof() const { return static_cast<int>(joints.size()); }
};

// A chain: modules in order from the base. modules[0]'s dock A is fixed to
// the arm base by `base_mount` (dock A's frame in the arm-base frame);
// connections[i] (i >= 1) is module i's dock A frame in module i-1's dock B
// frame. The camera is fixed to the last module's dock B.
struct Chain {
  Pose base_mount = Pose::Identity();
  std::vector<ModuleSpec> modules;
  std::vector<Pose> connections;  // same size as modules; connections[0] unused
  Pose camera_in_end_dock = Pose::Identity();
  int dof() const {
    int n = 0;
    for (const auto& m : modules) n += m.dof();
    return n;
  }
};

}  // namespace dock6d::world::model
