// PsoIk: the paper's Algorithm 2 (PSOIK), particle swarm optimisation in
// joint space with fitness F(q) = w_p * posError + w_o * orientError (Eq. 1).
//
// As written in the paper:
//   - m particles initialised uniformly inside the joint limits; p_i := x_i;
//     C := the best of them.
//   - while numIts < N and !qualityMet: for each particle, update each
//     element with the basic PSO equations, clamp the particle back into the
//     joint limits, evaluate, update p_i and C; qualityMet when
//     bestFitness < h (the sweep in progress is finished, as in the loop).
//   - returns C.
// Two documented departures, both for speed and both switchable:
//   - C (the global best the update pulls towards) is refreshed after every
//     block of kSwarmLanes (8) particles evaluated together with SIMD, not
//     after every single particle: within a block the particles see the C of
//     the block's start (with 1000 particles, 1/125 of a sweep of staleness).
//   - `use_seed = 1` puts the caller's seed in as particle 0 (the paper
//     ignores the current joints); default off.
//
// Constants (not given in the paper; the standard ones): inertia 0.7298 and
// acceleration constants c1 = c2 = 1.49618 (Clerc-Kennedy constriction, as
// popularised by Eberhart & Shi 2000); velocities clamped to vmax_fraction of
// each joint's range; initial velocities uniform in +-initial_speed_fraction
// of the range. Weights w_p = 1 /m and w_o = 0.1 /rad make 1 mm weigh like
// 0.57 deg. Random numbers come from per-lane xoshiro256+ streams seeded
// from `seed` at every call, so solve() is a function of (target, seed).
//
// Speed: particle state is SoA (x, v, p as dof x m arrays), all buffers are
// allocated once in the constructor; solve() allocates nothing but the
// result vector.
#pragma once

#include <cstdint>
#include <vector>

#include "skills/plan/swarm_ik.hpp"

namespace dock6d::skills::plan {

struct PsoIkOptions {
  int particles = 1000;                 // m (paper: 1000)
  int iterations = 500;                 // N (paper: 500)
  double quality = 1e-5;                // h: stop when bestFitness < h (0: run all N)
  double w_position = 1.0;              // w_p, per metre
  double w_orientation = 0.1;           // w_o, per radian
  double inertia = 0.7298;              // w in v = w v + ...
  double c_personal = 1.49618;          // c1 (towards p_i)
  double c_global = 1.49618;            // c2 (towards C)
  double vmax_fraction = 0.5;           // |v_j| <= fraction * (hi_j - lo_j)
  double initial_speed_fraction = 0.1;  // v_j(0) uniform in +-fraction * range
  bool use_seed = false;                // particle 0 := the caller's seed
  std::uint64_t seed = 1;               // random stream
  IkTolerance tolerance;                // for the status only
  // False with a reason when a value is out of range.
  bool is_valid(std::string* why) const;
};

class PsoIk final : public SwarmIkSolver<PsoIkOptions> {
 public:
  // Throws std::invalid_argument if the options are not valid.
  PsoIk(const world::kinematics::ChainKinematics& kin, PsoIkOptions options = {});
  std::string name() const override { return "pso"; }
  IkResult solve(const Pose& target, const Eigen::VectorXd& seed) override;

  // The raw algorithm: returns C and its fitness; `iterations` receives numIts.
  double run(const Pose& target, const Eigen::VectorXd* seed, Eigen::VectorXd& best,
             int* iterations);

 private:
  int stride_;  // particles rounded up to kSwarmLanes
  std::vector<double> x_, v_, p_, pf_, fx_;
  std::vector<double> lo_, hi_, vmax_, g_;
};

}  // namespace dock6d::skills::plan
