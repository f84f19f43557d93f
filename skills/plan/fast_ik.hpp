// FastIk: the IK solver dock6d uses by default.
//
// 1. Box-constrained Levenberg-Marquardt on the analytic geometric Jacobian,
//    from the caller's seed first (so consecutive solves along a path stay
//    on the same branch: no joint flips).
// 2. If that attempt stalls above tolerance, a global start: `global_samples`
//    random joint vectors inside the limits are scored with the paper's
//    fitness (SIMD batch, skills/plan/swarm_kernels.hpp) and LM restarts from
//    the best; repeated up to `max_attempts` times.
// 3. Returns kSolved as soon as both tolerances hold, otherwise the best pose
//    found (kBestEffort) with its errors: for an unreachable target that is
//    the closest reachable pose in the weighted sense below.
//
// The LM step minimises |J dq - e|^2 + lambda |dq|^2 with
// e = [p_target - p; s * log(R_target R^T)] (s = orientation_scale_m, so 1e-4
// rad weighs like 1e-5 m) and J's rows scaled alike, solved in the 6x6 form
// dq = J^T (J J^T + lambda I)^-1 e so the cost does not grow with the DOF.
// Joint limits: joints at a bound whose step points outward are frozen
// (their column removed) and the step recomputed; the result is clamped.
// lambda shrinks after an accepted step and grows after a rejected one.
// No allocation inside solve() beyond the result.
#pragma once

#include <cstdint>
#include <random>

#include "skills/plan/swarm_ik.hpp"

namespace dock6d::skills::plan {

struct FastIkOptions {
  IkTolerance tolerance;                // success: both met
  int max_iterations_per_attempt = 50;  // LM iterations before a restart
  int max_attempts = 60;                // the seed's attempt + restarts
  int global_samples = 64;              // random vectors scored per restart
  double orientation_scale_m = 0.1;     // metres per radian in the residual
  double initial_damping = 1e-4;        // lambda at the start of an attempt (m^2)
  double max_step_rad = 0.6;            // largest joint change in one LM step
  std::uint64_t seed = 1;               // random stream for restarts
  bool is_valid(std::string* why) const;
};

class FastIk final : public SwarmIkSolver<FastIkOptions> {
 public:
  // Throws std::invalid_argument if the options are not valid.
  FastIk(const world::kinematics::ChainKinematics& kin, FastIkOptions options = {});
  std::string name() const override { return "fast"; }
  IkResult solve(const Pose& target, const Eigen::VectorXd& seed) override;

 private:
  // One LM descent from q_ (in place). Returns true when the tolerances hold.
  bool descend(const Pose& target, int* iterations);
  // Residual of q (pose from FK) into e; returns the weighted squared norm.
  double residual(const Pose& pose, const Pose& target, Eigen::Matrix<double, 6, 1>& e) const;
  bool within_tolerance(const Eigen::Matrix<double, 6, 1>& e) const;

  std::mt19937_64 rng_;
  // Scratch, sized once.
  Eigen::VectorXd q_, q_try_, dq_, lo_, hi_;
  world::kinematics::Matrix6X j_, jf_;
  Eigen::Matrix<bool, Eigen::Dynamic, 1> frozen_;
  std::vector<double> samples_, sample_fitness_;
  int sample_stride_;
};

}  // namespace dock6d::skills::plan
