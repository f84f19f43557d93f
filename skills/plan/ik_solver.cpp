// The IK solver registry: names, parameters with ranges, and the factory.
#include "skills/plan/ik_solver.hpp"

#include <fmt/format.h>

#include <cmath>
#include <iterator>
#include <stdexcept>

#include "skills/plan/fast_ik.hpp"
#include "skills/plan/pso_ik.hpp"
#include "world/kinematics/pose_error.hpp"

namespace dock6d::skills::plan {
namespace {

const std::vector<IkParamSpec>& pso_params() {
  static const PsoIkOptions d;
  static const std::vector<IkParamSpec> specs = {
      {"particles", double(d.particles), 1, 1e6, "m, the number of particles"},
      {"iterations", double(d.iterations), 0, 1e6, "N, the most PSO iterations"},
      {"quality", d.quality, 0, 1e3, "h: stop when the best fitness is below it (0: run N)"},
      {"w_position", d.w_position, 0, 1e6, "w_p, fitness weight of the position error (per m)"},
      {"w_orientation", d.w_orientation, 0, 1e6, "w_o, weight of the Euler-angle error (per rad)"},
      {"inertia", d.inertia, 0, 2, "inertia weight of the velocity update"},
      {"c_personal", d.c_personal, 0, 5, "acceleration towards the particle's best"},
      {"c_global", d.c_global, 0, 5, "acceleration towards the swarm's best"},
      {"vmax_fraction", d.vmax_fraction, 1e-6, 10, "speed clamp as a fraction of the joint range"},
      {"initial_speed_fraction", d.initial_speed_fraction, 0, 10,
       "initial speeds, fraction of the joint range"},
      {"use_seed", 0, 0, 1, "1: the current joints are particle 0"},
      {"seed", double(d.seed), 0, 9007199254740992.0, "random stream"},
      {"tol_position_m", d.tolerance.position_m, 0, 1, "position tolerance for kSolved"},
      {"tol_rotation_rad", d.tolerance.rotation_rad, 0, 3.2, "rotation tolerance for kSolved"},
  };
  return specs;
}

const std::vector<IkParamSpec>& fast_params() {
  static const FastIkOptions d;
  static const std::vector<IkParamSpec> specs = {
      {"max_iterations_per_attempt", double(d.max_iterations_per_attempt), 1, 1e6,
       "LM iterations before a restart"},
      {"max_attempts", double(d.max_attempts), 1, 1e6, "attempts: from the seed, then restarts"},
      {"global_samples", double(d.global_samples), 1, 1e5,
       "random joint vectors scored to pick each restart"},
      {"orientation_scale_m", d.orientation_scale_m, 1e-6, 1e3,
       "metres per radian weighing rotation against position"},
      {"initial_damping", d.initial_damping, 1e-12, 1e3, "LM damping at the start (m^2)"},
      {"max_step_rad", d.max_step_rad, 1e-6, 10, "largest joint change per LM step"},
      {"seed", double(d.seed), 0, 9007199254740992.0, "random stream for restarts"},
      {"tol_position_m", d.tolerance.position_m, 1e-12, 1, "position tolerance"},
      {"tol_rotation_rad", d.tolerance.rotation_rad, 1e-12, 3.2, "rotation tolerance"},
  };
  return specs;
}

// The paper's preset takes only the tolerances and the random stream.
const std::vector<IkParamSpec>& pso_paper_params() {
  static const std::vector<IkParamSpec> specs = [] {
    std::vector<IkParamSpec> out;
    for (const auto& p : pso_params()) {
      if (p.name == "seed" || p.name == "tol_position_m" || p.name == "tol_rotation_rad" ||
          p.name == "quality") {
        out.push_back(p);
      }
    }
    return out;
  }();
  return specs;
}

// Checks `params` against `specs` and returns each value (or its default).
std::map<std::string, double> resolve(const std::string& solver,
                                      const std::vector<IkParamSpec>& specs,
                                      const IkParams& params) {
  std::map<std::string, double> out;
  for (const auto& s : specs) out[s.name] = s.default_value;
  for (const auto& [name, value] : params) {
    auto it =
        std::find_if(specs.begin(), specs.end(), [&](const auto& s) { return s.name == name; });
    if (it == specs.end()) {
      std::vector<std::string> names;
      for (const auto& s : specs) names.push_back(s.name);
      throw std::invalid_argument(
          fmt::format("unknown parameter '{}' of IK solver '{}' (expected one of: {})", name,
                      solver, fmt::join(names, ", ")));
    }
    if (!std::isfinite(value) || value < it->min_value || value > it->max_value) {
      throw std::invalid_argument(
          fmt::format("parameter '{}' of IK solver '{}' is {} (expected {}..{})", name, solver,
                      value, it->min_value, it->max_value));
    }
    out[name] = value;
  }
  return out;
}

PsoIkOptions pso_options(const std::map<std::string, double>& v) {
  PsoIkOptions o;
  o.particles = static_cast<int>(v.at("particles"));
  o.iterations = static_cast<int>(v.at("iterations"));
  o.quality = v.at("quality");
  o.w_position = v.at("w_position");
  o.w_orientation = v.at("w_orientation");
  o.inertia = v.at("inertia");
  o.c_personal = v.at("c_personal");
  o.c_global = v.at("c_global");
  o.vmax_fraction = v.at("vmax_fraction");
  o.initial_speed_fraction = v.at("initial_speed_fraction");
  o.use_seed = v.at("use_seed") != 0;
  o.seed = static_cast<std::uint64_t>(v.at("seed"));
  o.tolerance = {v.at("tol_position_m"), v.at("tol_rotation_rad")};
  return o;
}

}  // namespace

const char* to_string(IkStatus s) {
  constexpr const char* kNames[] = {"solved", "best_effort", "invalid_input"};
  static_assert(std::size(kNames) == static_cast<std::size_t>(IkStatus::kInvalidInput) + 1);
  const auto i = static_cast<std::size_t>(s);
  return i < std::size(kNames) ? kNames[i] : "?";
}

std::vector<std::string> ik_solver_names() { return {"fast", "pso", "pso_paper"}; }

const std::vector<IkParamSpec>& ik_solver_params(const std::string& name) {
  if (name == "fast") return fast_params();
  if (name == "pso") return pso_params();
  if (name == "pso_paper") return pso_paper_params();
  throw std::invalid_argument(fmt::format("unknown IK solver '{}' (expected one of: {})", name,
                                          fmt::join(ik_solver_names(), ", ")));
}

std::unique_ptr<IkSolver> make_ik_solver(const std::string& name,
                                         const world::kinematics::ChainKinematics& kin,
                                         const IkParams& params) {
  const auto v = resolve(name, ik_solver_params(name), params);
  if (name == "fast") {
    FastIkOptions o;
    o.max_iterations_per_attempt = static_cast<int>(v.at("max_iterations_per_attempt"));
    o.max_attempts = static_cast<int>(v.at("max_attempts"));
    o.global_samples = static_cast<int>(v.at("global_samples"));
    o.orientation_scale_m = v.at("orientation_scale_m");
    o.initial_damping = v.at("initial_damping");
    o.max_step_rad = v.at("max_step_rad");
    o.seed = static_cast<std::uint64_t>(v.at("seed"));
    o.tolerance = {v.at("tol_position_m"), v.at("tol_rotation_rad")};
    return std::make_unique<FastIk>(kin, o);
  }
  if (name == "pso") return std::make_unique<PsoIk>(kin, pso_options(v));
  // pso_paper: Algorithm 2 with the paper's 1000 particles x 500 iterations.
  auto all = resolve("pso", pso_params(), {});
  for (const auto& [k, value] : v) all[k] = value;
  all["particles"] = 1000;
  all["iterations"] = 500;
  return std::make_unique<PsoIk>(kin, pso_options(all));
}

void evaluate_ik_result(const world::kinematics::ChainKinematics& kin, const Pose& target,
                        const IkTolerance& tol, IkResult& r) {
  const Pose p = kin.end_dock(r.q);
  r.position_error_m = world::kinematics::position_error(p, target);
  r.rotation_error_rad = world::kinematics::angle_axis_error(p, target);
  r.euler_error_rad = world::kinematics::euler_error(p, target);
  r.status = (r.position_error_m < tol.position_m && r.rotation_error_rad < tol.rotation_rad &&
              kin.within_limits(r.q))
                 ? IkStatus::kSolved
                 : IkStatus::kBestEffort;
}

}  // namespace dock6d::skills::plan
