// Algorithm 2 (PSOIK) of the paper; see pso_ik.hpp.
#include "skills/plan/pso_ik.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace dock6d::skills::plan {

bool PsoIkOptions::is_valid(std::string* why) const {
  auto fail = [&](std::string m) {
    if (why) *why = std::move(m);
    return false;
  };
  if (particles < 1) return fail(fmt::format("particles is {} (expected >= 1)", particles));
  if (iterations < 0) return fail(fmt::format("iterations is {} (expected >= 0)", iterations));
  if (!(quality >= 0)) return fail("quality must be >= 0");
  if (!(w_position >= 0) || !(w_orientation >= 0) || w_position + w_orientation <= 0) {
    return fail("weights must be >= 0 and not both 0");
  }
  if (!(vmax_fraction > 0)) return fail("vmax_fraction must be > 0");
  if (!(initial_speed_fraction >= 0)) return fail("initial_speed_fraction must be >= 0");
  return true;
}

PsoIk::PsoIk(const world::kinematics::ChainKinematics& kin, PsoIkOptions options)
    : SwarmIkSolver("PsoIk", kin, options, options.w_position, options.w_orientation) {
  stride_ = swarm_stride(options_.particles);
  const std::size_t size = static_cast<std::size_t>(n_) * stride_;
  x_.assign(size, 0.0);
  v_.assign(size, 0.0);
  p_.assign(size, 0.0);
  pf_.assign(stride_, 0.0);
  fx_.assign(stride_, 0.0);
  g_.assign(n_, 0.0);
  for (int j = 0; j < n_; ++j) {
    lo_.push_back(kin.lower()[j]);
    hi_.push_back(kin.upper()[j]);
    vmax_.push_back(options_.vmax_fraction * (kin.upper()[j] - kin.lower()[j]));
  }
}

double PsoIk::run(const Pose& target, const Eigen::VectorXd* seed, Eigen::VectorXd& best,
                  int* iterations) {
  const int m = options_.particles;
  LaneRandom rng(options_.seed);
  fitness_.set_target(target);
  const PsoCoefficients k{options_.inertia, options_.c_personal, options_.c_global};

  // Line 5: m particles uniformly in the search space (and their velocities).
  alignas(64) double u[2 * kSwarmLanes];
  for (int j = 0; j < n_; ++j) {
    double* xj = &x_[static_cast<std::size_t>(j) * stride_];
    double* vj = &v_[static_cast<std::size_t>(j) * stride_];
    const double range = hi_[j] - lo_[j];
    for (int i = 0; i < stride_; i += kSwarmLanes) {
      rng.uniform(u, 2);
      for (int l = 0; l < kSwarmLanes; ++l) {
        xj[i + l] = lo_[j] + range * u[l];
        vj[i + l] = options_.initial_speed_fraction * range * (2.0 * u[kSwarmLanes + l] - 1.0);
      }
    }
  }
  if (seed && options_.use_seed) {
    for (int j = 0; j < n_; ++j)
      x_[static_cast<std::size_t>(j) * stride_] = std::clamp((*seed)[j], lo_[j], hi_[j]);
  }
  // Lines 6-10: p_i := x_i; C := the best.
  p_ = x_;
  fitness_.evaluate(x_.data(), stride_, 0, stride_, pf_.data());
  int best_i = 0;
  for (int i = 1; i < m; ++i) {
    if (pf_[i] < pf_[best_i]) best_i = i;
  }
  double best_fitness = pf_[best_i];
  for (int j = 0; j < n_; ++j) g_[j] = x_[static_cast<std::size_t>(j) * stride_ + best_i];
  bool quality_met = false;  // as in Algorithm 2: tested only inside the loop

  // Lines 11-27.
  int its = 0;
  while (its < options_.iterations && !quality_met) {
    for (int i0 = 0; i0 < m; i0 += kSwarmLanes) {
      pso_update_block(n_, stride_, i0, x_.data(), v_.data(), p_.data(), g_.data(), lo_.data(),
                       hi_.data(), vmax_.data(), k, rng);
      fitness_.evaluate(x_.data(), stride_, i0, kSwarmLanes, fx_.data());
      const int end = std::min(m, i0 + kSwarmLanes);
      for (int i = i0; i < end; ++i) {
        if (fx_[i] < pf_[i]) {
          pf_[i] = fx_[i];
          for (int j = 0; j < n_; ++j) {
            p_[static_cast<std::size_t>(j) * stride_ + i] =
                x_[static_cast<std::size_t>(j) * stride_ + i];
          }
          if (fx_[i] < best_fitness) {
            best_fitness = fx_[i];
            for (int j = 0; j < n_; ++j) g_[j] = x_[static_cast<std::size_t>(j) * stride_ + i];
            if (best_fitness < options_.quality) quality_met = true;
          }
        }
      }
    }
    ++its;
  }
  best = Eigen::Map<const Eigen::VectorXd>(g_.data(), n_);
  if (iterations) *iterations = its;
  return best_fitness;
}

IkResult PsoIk::solve(const Pose& target, const Eigen::VectorXd& seed) {
  IkResult r;
  if (seed.size() != n_ || !target.matrix().allFinite()) {
    r.q = seed.size() == n_ ? kin_.clamped(seed) : kin_.mid_limits();
    r.status = IkStatus::kInvalidInput;
    r.message = fmt::format("seed has {} values for {} joints or the target is not finite",
                            seed.size(), n_);
    return r;
  }
  double f = run(target, &seed, r.q, &r.iterations);
  evaluate_ik_result(kin_, target, options_.tolerance, r);
  r.message = fmt::format("pso: fitness {:.3g} after {} iterations of {} particles: {}", f,
                          r.iterations, options_.particles, to_string(r.status));
  return r;
}

}  // namespace dock6d::skills::plan
