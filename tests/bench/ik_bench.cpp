// Google Benchmark of the IK solvers against KDL's on the default arms
// (6 .. 30 DOF): each iteration solves the next of 256 seeded reachable
// targets from the mid-limit pose. Compare items_per_second (solves/s) of
// the rows with the same DOF; `dock6d bench ik` prints the success rates and
// errors alongside. Run: build/ik_bench --benchmark_filter=Dof/6
#include <benchmark/benchmark.h>

#include <memory>
#include <random>
#include <string>
#include <vector>

#include "app/kdl_peer.hpp"
#include "skills/plan/ik_solver.hpp"
#include "world/kinematics/chain_kinematics.hpp"
#include "world/model/chain_io.hpp"

namespace {

namespace plan = dock6d::skills::plan;
namespace k = dock6d::world::kinematics;
namespace m = dock6d::world::model;

struct Setup {
  m::Chain chain;
  std::unique_ptr<k::ChainKinematics> kin;
  std::vector<k::Pose> targets;
  explicit Setup(int modules) : chain(m::load_default_arm(modules)) {
    kin = std::make_unique<k::ChainKinematics>(chain);
    std::mt19937_64 rng(1);
    Eigen::VectorXd q(kin->dof());
    for (int t = 0; t < 256; ++t) {
      for (int j = 0; j < kin->dof(); ++j) {
        q[j] = std::uniform_real_distribution<double>(kin->lower()[j], kin->upper()[j])(rng);
      }
      targets.push_back(kin->end_dock(q));
    }
  }
};

void run(benchmark::State& state, Setup& s, plan::IkSolver& solver) {
  const Eigen::VectorXd seed = s.kin->mid_limits();
  std::size_t i = 0, solved = 0, n = 0;
  for (auto _ : state) {
    const plan::IkResult r = solver.solve(s.targets[i++ % s.targets.size()], seed);
    solved += r.status == plan::IkStatus::kSolved;
    ++n;
    benchmark::DoNotOptimize(r.q.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(n));
  state.counters["success_pct"] = 100.0 * double(solved) / double(n);
}

int modules_for(int dof) { return dof / 3; }

// The benchmark's arm: its argument is the DOF.
Setup setup_of(const benchmark::State& state) {
  return Setup(modules_for(static_cast<int>(state.range(0))));
}

// A solver of make_ik_solver, by name.
void run_solver(benchmark::State& state, const std::string& name,
                const plan::IkParams& params = {}) {
  Setup s = setup_of(state);
  auto ik = plan::make_ik_solver(name, *s.kin, params);
  run(state, s, *ik);
}

// KDL's solver of that kind.
void run_kdl(benchmark::State& state, dock6d::tools::KdlIkPeer::Kind kind) {
  Setup s = setup_of(state);
  dock6d::tools::KdlIkPeer ik(s.chain, *s.kin, kind);
  run(state, s, ik);
}

void BM_Fast(benchmark::State& state) { run_solver(state, "fast"); }
void BM_KdlLma(benchmark::State& state) { run_kdl(state, dock6d::tools::KdlIkPeer::Kind::kLma); }
void BM_KdlNrJl(benchmark::State& state) { run_kdl(state, dock6d::tools::KdlIkPeer::Kind::kNrJl); }
void BM_PsoPaper(benchmark::State& state) { run_solver(state, "pso_paper"); }
// The full 1000 x 500 sweep (no early exit): the paper's worst case.
void BM_PsoPaperFull(benchmark::State& state) { run_solver(state, "pso_paper", {{"quality", 0}}); }

void BM_EndDockFk(benchmark::State& state) {
  Setup s = setup_of(state);
  Eigen::VectorXd q = s.kin->mid_limits().array() + 0.3;
  for (auto _ : state) {
    q[0] += 1e-9;
    benchmark::DoNotOptimize(s.kin->end_dock(q).translation().x());
  }
}

void BM_EndDockFkAndJacobian(benchmark::State& state) {
  Setup s = setup_of(state);
  Eigen::VectorXd q = s.kin->mid_limits().array() + 0.3;
  k::Pose p;
  k::Matrix6X j(6, s.kin->dof());
  for (auto _ : state) {
    q[0] += 1e-9;
    s.kin->end_dock_with_jacobian(q, p, j);
    benchmark::DoNotOptimize(j.data());
  }
}

#define DOF_ARGS ArgName("Dof")->Arg(6)->Arg(9)->Arg(12)->Arg(18)->Arg(30)
BENCHMARK(BM_Fast)->DOF_ARGS->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_KdlLma)->DOF_ARGS->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_KdlNrJl)->DOF_ARGS->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PsoPaper)
    ->ArgName("Dof")
    ->Arg(6)
    ->Arg(12)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(20);
BENCHMARK(BM_PsoPaperFull)->ArgName("Dof")->Arg(6)->Unit(benchmark::kMillisecond)->Iterations(10);
BENCHMARK(BM_EndDockFk)->DOF_ARGS;
BENCHMARK(BM_EndDockFkAndJacobian)->DOF_ARGS;

}  // namespace
