// Consistency checks and aggregation for the module/chain model.
#include "world/model/chain.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace dock6d::world::model {
namespace {

bool fail(std::string* why, std::string message) {
  if (why) *why = std::move(message);
  return false;
}

bool is_rigid(const Pose& p) {
  const Eigen::Matrix3d r = p.linear();
  return (r.transpose() * r - Eigen::Matrix3d::Identity()).norm() < 1e-6 &&
         std::abs(r.determinant() - 1.0) < 1e-6 && p.translation().allFinite();
}

}  // namespace

Pose mated_connection(double turn_rad) {
  Pose p = Pose::Identity();
  p.linear() = (Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()) *
                Eigen::AngleAxisd(turn_rad, Eigen::Vector3d::UnitZ()))
                   .toRotationMatrix();
  return p;
}

bool ModuleSpec::is_valid(std::string* why) const {
  if (joints.empty()) return fail(why, fmt::format("module '{}' has no joints", name));
  if (links.size() != joints.size() + 1) {
    return fail(why, fmt::format("module '{}' has {} links for {} joints (expected {})", name,
                                 links.size(), joints.size(), joints.size() + 1));
  }
  for (const auto& j : joints) {
    if (std::abs(j.axis.norm() - 1.0) > 1e-9) {
      return fail(why, fmt::format("joint '{}': axis is not a unit vector (norm {})", j.name,
                                   j.axis.norm()));
    }
    if (!(j.lower_rad <= j.upper_rad)) {
      return fail(why, fmt::format("joint '{}': lower limit {} above upper limit {}", j.name,
                                   j.lower_rad, j.upper_rad));
    }
    if (!(j.max_speed_rad_s > 0)) {
      return fail(why, fmt::format("joint '{}': speed limit must be positive", j.name));
    }
    if (!(j.max_torque_nm > 0)) {
      return fail(why, fmt::format("joint '{}': torque limit must be positive", j.name));
    }
    if (!is_rigid(j.origin)) return fail(why, fmt::format("joint '{}': origin is not rigid", j.name));
  }
  for (const auto& l : links) {
    if (!(l.mass_kg >= 0)) return fail(why, fmt::format("link '{}': negative mass", l.name));
    if ((l.box_size_m.array() < 0).any()) {
      return fail(why, fmt::format("link '{}': negative box size", l.name));
    }
    if ((l.inertia - l.inertia.transpose()).norm() > 1e-12) {
      return fail(why, fmt::format("link '{}': inertia is not symmetric", l.name));
    }
  }
  if (!is_rigid(dock_b)) return fail(why, fmt::format("module '{}': dock_b is not rigid", name));
  return true;
}

bool Chain::is_valid(std::string* why) const {
  if (connections.size() != modules.size()) {
    return fail(why, fmt::format("chain has {} connections for {} modules (expected equal)",
                                 connections.size(), modules.size()));
  }
  for (const auto& m : modules) {
    if (!m.is_valid(why)) return false;
  }
  for (const auto& c : connections) {
    if (!is_rigid(c)) return fail(why, "a connection is not rigid");
  }
  if (!is_rigid(base_mount)) return fail(why, "base_mount is not rigid");
  if (!is_rigid(camera_in_end_dock)) return fail(why, "camera_in_end_dock is not rigid");
  return true;
}

void Chain::append(const ModuleSpec& module, const Pose& connection) {
  std::string why;
  if (!module.is_valid(&why)) throw std::invalid_argument("Chain::append: " + why);
  if (!is_rigid(connection)) throw std::invalid_argument("Chain::append: connection is not rigid");
  modules.push_back(module);
  connections.push_back(modules.size() == 1 ? Pose::Identity() : connection);
}

}  // namespace dock6d::world::model
