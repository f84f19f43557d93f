// Flattening a Chain into per-joint fixed transforms, and the FK/Jacobian
// passes over them (see chain_kinematics.hpp).
#include "world/kinematics/chain_kinematics.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace dock6d::world::kinematics {
namespace {

// A rotation P with P * z = axis, so Rot(axis, q) = P Rz(q) P^T.
Eigen::Matrix3d z_to_axis(const Eigen::Vector3d& axis) {
  return Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis.normalized())
      .toRotationMatrix();
}

// r <- r * Rz(q), t unchanged.
inline void rotate_z(Eigen::Matrix3d& r, double c, double s) {
  const Eigen::Vector3d c0 = r.col(0);
  const Eigen::Vector3d c1 = r.col(1);
  r.col(0) = c * c0 + s * c1;
  r.col(1) = c * c1 - s * c0;
}

// (r, t) <- (r, t) * step * Rz(q): on through one joint at angle q.
inline void through_joint(const JointStep& step, double q, Eigen::Matrix3d& r, Eigen::Vector3d& t) {
  t += r * step.trans;
  r = r * step.rot;
  rotate_z(r, std::cos(q), std::sin(q));
}

// The frame `offset` from (r, t).
inline Pose placed(const Eigen::Matrix3d& r, const Eigen::Vector3d& t, const Pose& offset) {
  Pose out;
  out.linear() = r * offset.linear();
  out.translation() = t + r * offset.translation();
  out.makeAffine();
  return out;
}

}  // namespace

ChainKinematics::ChainKinematics(const model::Chain& chain) {
  std::string why;
  if (!chain.is_valid(&why)) throw std::invalid_argument("ChainKinematics: " + why);
  if (chain.modules.empty())
    throw std::invalid_argument("ChainKinematics: the chain has no modules");
  const int n = chain.dof();
  lower_.resize(n);
  upper_.resize(n);
  max_speed_.resize(n);
  // `prev` is the frame the next joint's origin is given in, expressed in
  // the canonical frame of the previous joint (or the arm base).
  Pose prev = chain.base_mount;
  int prev_joint = -1;
  int k = 0;
  for (std::size_t mi = 0; mi < chain.modules.size(); ++mi) {
    const model::ModuleSpec& mod = chain.modules[mi];
    if (mi > 0) prev = prev * chain.connections[mi];
    dock_a_.push_back({prev_joint, prev});
    module_first_joint_.push_back(k);
    for (const model::JointSpec& js : mod.joints) {
      const Eigen::Matrix3d p = z_to_axis(js.axis);
      const Pose a = prev * js.origin;
      steps_.push_back({a.linear() * p, a.translation()});
      axis_to_z_.push_back(p);
      lower_[k] = js.lower_rad;
      upper_[k] = js.upper_rad;
      max_speed_[k] = js.max_speed_rad_s;
      prev = Pose::Identity();
      prev.linear() = p.transpose();  // joint frame = C_k * P_k^T
      prev_joint = k;
      ++k;
    }
    prev = prev * mod.dock_b;
    dock_b_.push_back({prev_joint, prev});
  }
  end_dock_ = dock_b_.back();
  const FrameRef& camera_dock = dock_b_[static_cast<std::size_t>(chain.camera_module_index())];
  camera_ = {camera_dock.joint, camera_dock.offset * chain.camera_in_end_dock};
}

bool ChainKinematics::within_limits(const Eigen::Ref<const Eigen::VectorXd>& q, double tol) const {
  if (q.size() != dof()) return false;
  for (int i = 0; i < dof(); ++i) {
    if (!(q[i] >= lower_[i] - tol && q[i] <= upper_[i] + tol)) return false;
  }
  return true;
}

Eigen::VectorXd ChainKinematics::clamped(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  return q.cwiseMax(lower_).cwiseMin(upper_);
}

FrameRef ChainKinematics::joint_ref(int k) const {
  if (k < 0 || k >= dof()) throw std::out_of_range("joint_ref: no joint " + std::to_string(k));
  Pose off = Pose::Identity();
  off.linear() = axis_to_z_[k].transpose();
  return {k, off};
}

FrameRef ChainKinematics::dock_a_ref(int m) const { return dock_a_.at(m); }
FrameRef ChainKinematics::dock_b_ref(int m) const { return dock_b_.at(m); }

FrameRef ChainKinematics::link_ref(int m, int l) const {
  const int first = module_first_joint_.at(m);
  const int joints = (m + 1 < module_count() ? module_first_joint_[m + 1] : dof()) - first;
  if (l < 0 || l > joints) throw std::out_of_range("link_ref: no link " + std::to_string(l));
  return l == 0 ? dock_a_[m] : joint_ref(first + l - 1);
}

std::vector<FrameRef> ChainKinematics::all_link_refs() const {
  std::vector<FrameRef> out;
  for (int m = 0; m < module_count(); ++m) {
    const int joints =
        (m + 1 < module_count() ? module_first_joint_[m + 1] : dof()) - module_first_joint_[m];
    for (int l = 0; l <= joints; ++l) out.push_back(link_ref(m, l));
  }
  return out;
}

Pose ChainKinematics::frame(const Eigen::Ref<const Eigen::VectorXd>& q, const FrameRef& f) const {
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  for (int k = 0; k <= f.joint; ++k) {
    through_joint(steps_[k], q[k], r, t);
  }
  return placed(r, t, f.offset);
}

void ChainKinematics::frames(const Eigen::Ref<const Eigen::VectorXd>& q,
                             const std::vector<FrameRef>& refs, std::vector<Pose>& out) const {
  out.resize(refs.size());
  // One pass over the joints; frames are emitted when their joint is reached.
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  auto emit = [&](int joint) {
    for (std::size_t i = 0; i < refs.size(); ++i) {
      if (refs[i].joint == joint) out[i] = placed(r, t, refs[i].offset);
    }
  };
  emit(-1);
  for (int k = 0; k < dof(); ++k) {
    through_joint(steps_[k], q[k], r, t);
    emit(k);
  }
}

void ChainKinematics::jacobian(const Eigen::Ref<const Eigen::VectorXd>& q, const FrameRef& at,
                               Eigen::Ref<Matrix6X> j) const {
  if (j.cols() != dof()) throw std::invalid_argument("jacobian: J must have dof columns");
  j.setZero();
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  // First pass: joint origins into rows 0-2, axes into rows 3-5.
  for (int k = 0; k <= at.joint; ++k) {
    through_joint(steps_[k], q[k], r, t);
    j.block<3, 1>(0, k) = t;
    j.block<3, 1>(3, k) = r.col(2);
  }
  const Eigen::Vector3d p_end = t + r * at.offset.translation();
  for (int k = 0; k <= at.joint; ++k) {
    const Eigen::Vector3d z = j.block<3, 1>(3, k);
    j.block<3, 1>(0, k) = z.cross(p_end - j.block<3, 1>(0, k));
  }
}

Matrix6X ChainKinematics::jacobian(const Eigen::Ref<const Eigen::VectorXd>& q) const {
  Matrix6X j(6, dof());
  jacobian(q, end_dock_, j);
  return j;
}

void ChainKinematics::end_dock_with_jacobian(const Eigen::Ref<const Eigen::VectorXd>& q, Pose& pose,
                                             Eigen::Ref<Matrix6X> j) const {
  const int n = dof();
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  for (int k = 0; k < n; ++k) {
    through_joint(steps_[k], q[k], r, t);
    j.block<3, 1>(0, k) = t;
    j.block<3, 1>(3, k) = r.col(2);
  }
  pose.linear() = r * end_dock_.offset.linear();
  pose.translation() = t + r * end_dock_.offset.translation();
  pose.makeAffine();
  const Eigen::Vector3d p_end = pose.translation();
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d z = j.block<3, 1>(3, k);
    j.block<3, 1>(0, k) = z.cross(p_end - j.block<3, 1>(0, k));
  }
}

}  // namespace dock6d::world::kinematics
