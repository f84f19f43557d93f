// What the two swarm-scored IK solvers (FastIk, PsoIk) share: the chain,
// their options, checked when the solver is built, whose `tolerance` is the
// solver's, and the fitness (swarm_kernels.hpp) they score joint vectors with.
#pragma once

#include <stdexcept>
#include <string>

#include "skills/plan/ik_solver.hpp"
#include "skills/plan/swarm_kernels.hpp"

namespace dock6d::skills::plan {

// `count` rounded up to whole blocks of kSwarmLanes: the stride of SoA
// storage for that many joint vectors.
inline int swarm_stride(int count) { return (count + kSwarmLanes - 1) / kSwarmLanes * kSwarmLanes; }

// Options has `IkTolerance tolerance` and `bool is_valid(std::string* why) const`.
template <class Options>
class SwarmIkSolver : public IkSolver {
 public:
  const IkTolerance& tolerance() const final { return options_.tolerance; }
  const Options& options() const { return options_; }

 protected:
  // Throws std::invalid_argument ("<solver>: <why>") if the options are not
  // valid. The fitness weighs position and orientation errors alike
  // (w_position per metre, w_orientation per radian).
  SwarmIkSolver(const char* solver, const world::kinematics::ChainKinematics& kin,
                const Options& options, double w_position, double w_orientation)
      : kin_(kin), options_(options), fitness_(kin, w_position, w_orientation), n_(kin.dof()) {
    std::string why;
    if (!options_.is_valid(&why)) throw std::invalid_argument(std::string(solver) + ": " + why);
  }

  const world::kinematics::ChainKinematics& kin_;
  Options options_;
  BatchFitness fitness_;
  int n_;
};

}  // namespace dock6d::skills::plan
