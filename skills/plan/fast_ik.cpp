// FastIk: box-constrained LM with sampled restarts; see fast_ik.hpp.
#include "skills/plan/fast_ik.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "world/kinematics/pose_error.hpp"

namespace dock6d::skills::plan {

namespace kin = world::kinematics;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

bool FastIkOptions::is_valid(std::string* why) const {
  auto fail = [&](std::string m) {
    if (why) *why = std::move(m);
    return false;
  };
  if (!(tolerance.position_m > 0) || !(tolerance.rotation_rad > 0)) {
    return fail("tolerances must be > 0");
  }
  if (max_iterations_per_attempt < 1) return fail("max_iterations_per_attempt must be >= 1");
  if (max_attempts < 1) return fail("max_attempts must be >= 1");
  if (global_samples < 1) return fail("global_samples must be >= 1");
  if (!(orientation_scale_m > 0)) return fail("orientation_scale_m must be > 0");
  if (!(initial_damping > 0)) return fail("initial_damping must be > 0");
  if (!(max_step_rad > 0)) return fail("max_step_rad must be > 0");
  return true;
}

FastIk::FastIk(const kin::ChainKinematics& kin, FastIkOptions options)
    : SwarmIkSolver("FastIk", kin, options, 1.0, options.orientation_scale_m), rng_(options.seed) {
  q_.resize(n_);
  q_try_.resize(n_);
  dq_.resize(n_);
  lo_ = kin.lower();
  hi_ = kin.upper();
  j_.resize(6, n_);
  jf_.resize(6, n_);
  frozen_.resize(n_);
  sample_stride_ = swarm_stride(options_.global_samples);
  samples_.assign(static_cast<std::size_t>(n_) * sample_stride_, 0.0);
  sample_fitness_.assign(sample_stride_, 0.0);
}

double FastIk::residual(const Pose& pose, const Pose& target, Vector6& e) const {
  e.head<3>() = target.translation() - pose.translation();
  e.tail<3>() =
      options_.orientation_scale_m * kin::rotation_log(target.linear() * pose.linear().transpose());
  return e.squaredNorm();
}

bool FastIk::within_tolerance(const Vector6& e) const {
  return e.head<3>().norm() < options_.tolerance.position_m &&
         e.tail<3>().norm() < options_.tolerance.rotation_rad * options_.orientation_scale_m;
}

bool FastIk::descend(const Pose& target, int* iterations) {
  const double s = options_.orientation_scale_m;
  Pose pose;
  Vector6 e, e_try;
  kin_.end_dock_with_jacobian(q_, pose, j_);
  double cost = residual(pose, target, e);
  double lambda = options_.initial_damping;
  bool need_jacobian = false;
  for (int it = 0; it < options_.max_iterations_per_attempt; ++it) {
    if (within_tolerance(e)) return true;
    if (need_jacobian) {
      kin_.end_dock_with_jacobian(q_, pose, j_);
      need_jacobian = false;
    }
    ++*iterations;
    j_.bottomRows<3>() *= s;
    // Box constraints: freeze joints at a bound that the step would push out.
    frozen_.setConstant(false);
    for (int pass = 0; pass < 3; ++pass) {
      jf_ = j_;
      for (int c = 0; c < n_; ++c) {
        if (frozen_[c]) jf_.col(c).setZero();
      }
      Matrix6 a = jf_ * jf_.transpose();
      a.diagonal().array() += lambda;
      const Vector6 y = a.llt().solve(e);
      dq_.noalias() = jf_.transpose() * y;
      bool changed = false;
      for (int c = 0; c < n_; ++c) {
        if (frozen_[c]) continue;
        if ((q_[c] <= lo_[c] && dq_[c] < 0) || (q_[c] >= hi_[c] && dq_[c] > 0)) {
          frozen_[c] = true;
          changed = true;
        }
      }
      if (!changed) break;
    }
    const double biggest = dq_.cwiseAbs().maxCoeff();
    if (biggest > options_.max_step_rad) dq_ *= options_.max_step_rad / biggest;
    if (biggest < 1e-14) return false;  // no descent direction left
    q_try_ = (q_ + dq_).cwiseMax(lo_).cwiseMin(hi_);
    const Pose pose_try = kin_.end_dock(q_try_);
    const double cost_try = residual(pose_try, target, e_try);
    if (cost_try < cost) {
      q_.swap(q_try_);
      e = e_try;
      cost = cost_try;
      lambda = std::max(lambda * 0.2, 1e-12);
      need_jacobian = true;
    } else {
      j_.bottomRows<3>() /= s;  // keep J unscaled for the next try
      lambda *= 8.0;
      if (lambda > 1e3) return false;  // stuck in a local minimum
    }
  }
  return within_tolerance(e);
}

IkResult FastIk::solve(const Pose& target, const Eigen::VectorXd& seed) {
  IkResult r;
  if (seed.size() != n_ || !seed.allFinite() || !target.matrix().allFinite()) {
    r.q = seed.size() == n_ && seed.allFinite() ? kin_.clamped(seed) : kin_.mid_limits();
    r.status = IkStatus::kInvalidInput;
    r.message = fmt::format("fast: seed has {} values for {} joints, or seed/target not finite",
                            seed.size(), n_);
    evaluate_ik_result(kin_, target.matrix().allFinite() ? target : Pose::Identity(),
                       options_.tolerance, r);
    r.status = IkStatus::kInvalidInput;
    return r;
  }
  rng_.seed(options_.seed);
  fitness_.set_target(target);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::VectorXd best = kin_.clamped(seed);
  double best_cost = std::numeric_limits<double>::infinity();
  int iterations = 0;
  int attempt = 0;
  bool solved = false;
  for (; attempt < options_.max_attempts && !solved; ++attempt) {
    if (attempt == 0) {
      q_ = kin_.clamped(seed);
    } else {
      // Global start: the fittest of a batch of uniform samples.
      for (int j = 0; j < n_; ++j) {
        double* row = &samples_[static_cast<std::size_t>(j) * sample_stride_];
        for (int i = 0; i < sample_stride_; ++i) row[i] = lo_[j] + (hi_[j] - lo_[j]) * unit(rng_);
      }
      fitness_.evaluate(samples_.data(), sample_stride_, 0, options_.global_samples,
                        sample_fitness_.data());
      const int pick =
          static_cast<int>(std::min_element(sample_fitness_.begin(),
                                            sample_fitness_.begin() + options_.global_samples) -
                           sample_fitness_.begin());
      for (int j = 0; j < n_; ++j)
        q_[j] = samples_[static_cast<std::size_t>(j) * sample_stride_ + pick];
    }
    solved = descend(target, &iterations);
    Vector6 e;
    const double cost = residual(kin_.end_dock(q_), target, e);
    if (solved || cost < best_cost) {
      best = q_;
      best_cost = cost;
    }
  }
  r.q = best;
  r.iterations = iterations;
  evaluate_ik_result(kin_, target, options_.tolerance, r);
  if (r.status == IkStatus::kSolved) {
    r.message = fmt::format("fast: solved in {} LM iterations, {} attempt(s)", iterations, attempt);
  } else {
    r.message = fmt::format(
        "fast: target not reached after {} attempts: best pose is {:.3g} mm and {:.3g} deg off",
        attempt, r.position_error_m * 1e3, r.rotation_error_rad * 180.0 / M_PI);
  }
  return r;
}

}  // namespace dock6d::skills::plan
