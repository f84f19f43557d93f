// SIMD-friendly kernels for swarm IK: the paper's fitness (Eq. 1) of a block
// of joint vectors at once, and the PSO velocity/position update of a block,
// with one seeded xoshiro256+ stream per lane. Storage is SoA: value j of
// particle i is at x[j * stride + i], so one lane loop touches contiguous
// memory and the compiler vectorises it (the .cpp builds AVX-512, AVX2+FMA
// and baseline clones, picked at load time).
//
// Math: sin/cos and atan2 are evaluated with branch-free polynomials
// (Taylor series on [-pi/4, pi/4] for sin/cos, the Cephes rational for
// atan), accurate to ~1e-15, so every lane does the same work.
#pragma once

#include <cstdint>
#include <vector>

#include "world/kinematics/chain_kinematics.hpp"

namespace dock6d::skills::plan {

inline constexpr int kSwarmLanes = 8;

// The fitness F(q) = w_p * posError + w_o * orientError of the end dock,
// orientError the magnitude of the Z-Y-X Euler angles of R_target^T R(q)
// (world/kinematics/pose_error.hpp), for many q at once.
class BatchFitness {
 public:
  BatchFitness(const world::kinematics::ChainKinematics& kin, double w_position,
               double w_orientation);
  void set_target(const Eigen::Isometry3d& target);
  int dof() const { return n_; }
  // out[i] = F(particle i) for i in [first, first + count); x is SoA with
  // `stride` (>= first + count rounded up to kSwarmLanes, padding readable).
  void evaluate(const double* x, int stride, int first, int count, double* out) const;
  // One joint vector (scalar path, same math).
  double evaluate_one(const Eigen::VectorXd& q) const;

 private:
  int n_;
  std::vector<double> steps_;  // per joint: 16 doubles (swarm_kernels_body.inc)
  double tail_[12];            // end dock in the last canonical joint frame
  double target_[12];          // target rotation row-major (9), translation (3)
  double w_p_, w_o_;
};

// Seeded per-lane random streams (xoshiro256+), SoA state.
struct LaneRandom {
  alignas(64) std::uint64_t s[4][kSwarmLanes];
  explicit LaneRandom(std::uint64_t seed);
  // out[l] uniform in [0, 1) for each lane l, `count` draws per lane in
  // out[k * kSwarmLanes + l].
  void uniform(double* out, int count);
};

// PSO constants of the basic (inertia-weight) update, per dimension j:
//   v = inertia * v + c_personal * r1 * (p - x) + c_global * r2 * (g_j - x)
//   v = clamp(v, -vmax_j, vmax_j);  x = clamp(x + v, lo_j, hi_j)
struct PsoCoefficients {
  double inertia;
  double c_personal;
  double c_global;
};

// Updates lanes [first, first + kSwarmLanes) of x and v towards the personal
// bests p and the global best g (size n), drawing from `rng`.
void pso_update_block(int n, int stride, int first, double* x, double* v, const double* p,
                      const double* g, const double* lo, const double* hi, const double* vmax,
                      const PsoCoefficients& k, LaneRandom& rng);

// Exposed for tests: the polynomial sin/cos and atan2 the kernels use.
void swarm_sincos(double x, double* s, double* c);
double swarm_atan2(double y, double x);

}  // namespace dock6d::skills::plan
