// Ceres plumbing shared by the calibration problems (see solver_support.hpp).
#include "calibration/solver_support.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <map>

#include "calibration/calibration_error.hpp"

namespace dock6d::calibration {

void throw_too_few_views(const std::string& what, const std::string& problem, std::size_t found,
                         std::size_t without, int needed) {
  throw DegenerateDataError(fmt::format(
      "too few {} for the {}: the board was found in {} image(s) ({} without it), need at least {}",
      what, problem, found, without, needed));
}

void throw_too_little_rotation(const std::string& problem, const std::string& part,
                               double spread_deg, double needed_deg) {
  throw DegenerateDataError(
      fmt::format("too little rotation for the {}: the {} turns {:.2f} deg (RMS) about its second "
                  "axis, need at least {:.2f} deg about two axes",
                  problem, part, spread_deg, needed_deg));
}

void add_pose_scalars(std::vector<ScalarRef>& out, double* block, const std::string& prefix,
                      double rot_scale_rad, double trans_scale_m) {
  static const char* names[6] = {"rx", "ry", "rz", "tx", "ty", "tz"};
  for (int i = 0; i < 6; ++i)
    out.push_back({block, 6, i, prefix + "." + names[i], i < 3 ? "rad" : "m",
                   i < 3 ? rot_scale_rad : trans_scale_m});
}

void add_intrinsics_scalars(std::vector<ScalarRef>& out, double* block) {
  static const char* names[9] = {"fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3"};
  static const double scales[9] = {5, 5, 5, 5, 0.01, 0.01, 0.001, 0.001, 0.01};
  for (int i = 0; i < 9; ++i) out.push_back({block, 9, i, names[i], i < 4 ? "px" : "", scales[i]});
}

std::vector<int> dependent_scalars(ceres::Problem& problem, const std::vector<ScalarRef>& scalars,
                                   const std::vector<ceres::ResidualBlockId>& residuals,
                                   double relative_tolerance) {
  // The Jacobian over the distinct blocks, in ambient coordinates (the
  // blocks have no manifold yet).
  std::vector<double*> blocks;
  std::map<double*, int> offset;
  int cols = 0;
  for (const auto& s : scalars) {
    if (offset.count(s.block)) continue;
    offset[s.block] = cols;
    blocks.push_back(s.block);
    cols += s.block_size;
  }
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = blocks;
  eo.residual_blocks = residuals;
  ceres::CRSMatrix crs;
  problem.Evaluate(eo, nullptr, nullptr, nullptr, &crs);
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r)
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) j(r, crs.cols[k]) = crs.values[k];
  // Greedy Gram-Schmidt in keep-first order (twice for numerical safety).
  std::vector<Eigen::VectorXd> basis;
  std::vector<int> dependent;
  for (int i = 0; i < static_cast<int>(scalars.size()); ++i) {
    const auto& s = scalars[i];
    Eigen::VectorXd c = j.col(offset[s.block] + s.index) * s.scale;
    const double norm = c.norm();
    if (norm <= 0) {
      dependent.push_back(i);
      continue;
    }
    for (int pass = 0; pass < 2; ++pass)
      for (const auto& b : basis) c -= b.dot(c) * b;
    if (c.norm() < relative_tolerance * norm) {
      dependent.push_back(i);
    } else {
      basis.push_back(c / c.norm());
    }
  }
  return dependent;
}

void hold_scalars(ceres::Problem& problem, const std::vector<ScalarRef>& scalars,
                  const std::set<int>& held) {
  std::map<double*, std::pair<int, std::vector<int>>> per_block;
  for (int i = 0; i < static_cast<int>(scalars.size()); ++i) {
    auto& e = per_block[scalars[i].block];
    e.first = scalars[i].block_size;
    if (held.count(i)) e.second.push_back(scalars[i].index);
  }
  for (auto& [block, e] : per_block) {
    if (e.second.empty() || !problem.HasParameterBlock(block)) continue;
    if (static_cast<int>(e.second.size()) == e.first) {
      problem.SetParameterBlockConstant(block);
    } else {
      problem.SetManifold(block, new ceres::SubsetManifold(e.first, e.second));
    }
  }
}

void solve(ceres::Problem& problem, int max_iterations, SolveSummary& summary) {
  ceres::Solver::Options o;
  o.max_num_iterations = max_iterations;
  o.linear_solver_type = ceres::DENSE_SCHUR;
  o.num_threads = 1;
  o.function_tolerance = 1e-10;
  o.parameter_tolerance = 1e-10;
  o.gradient_tolerance = 1e-12;
  ceres::Solver::Summary s;
  ceres::Solve(o, &problem, &s);
  summary.status = ceres::TerminationTypeToString(s.termination_type);
  summary.message = s.message;
  summary.iterations = static_cast<int>(s.iterations.size()) - 1;
  summary.usable = s.IsSolutionUsable() && s.termination_type != ceres::FAILURE;
}

double reprojection_rms_px(ceres::Problem& problem,
                           const std::vector<ceres::ResidualBlockId>& residuals, double sigma_px) {
  ceres::Problem::EvaluateOptions eo;
  eo.residual_blocks = residuals;
  eo.apply_loss_function = false;
  std::vector<double> r;
  problem.Evaluate(eo, nullptr, &r, nullptr, nullptr);
  if (r.empty()) return 0;
  double ss = 0;
  for (double v : r) ss += v * v;
  const double corners = static_cast<double>(r.size()) / 2;
  return sigma_px * std::sqrt(ss / corners);
}

void fill_parameters(ceres::Problem& problem, const std::vector<ScalarRef>& scalars,
                     const std::set<int>& held, SolveSummary& summary) {
  std::vector<const double*> blocks;
  for (const auto& s : scalars) {
    bool have = false;
    for (const double* b : blocks) have = have || b == s.block;
    if (!have && problem.HasParameterBlock(s.block) && !problem.IsParameterBlockConstant(s.block))
      blocks.push_back(s.block);
  }
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  co.null_space_rank = -1;
  co.num_threads = 1;
  ceres::Covariance cov(co);
  std::vector<std::pair<const double*, const double*>> pairs;
  for (const double* b : blocks) pairs.emplace_back(b, b);
  const bool ok = cov.Compute(pairs, &problem);
  if (!ok) summary.message += " (covariance could not be computed: sigmas are NaN)";
  std::map<const double*, Eigen::MatrixXd> c;
  for (const double* b : blocks) {
    const int n = problem.ParameterBlockSize(b);
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> m(n, n);
    m.setConstant(std::numeric_limits<double>::quiet_NaN());
    if (ok) cov.GetCovarianceBlock(b, b, m.data());
    c[b] = m;
  }
  summary.parameters.clear();
  for (int i = 0; i < static_cast<int>(scalars.size()); ++i) {
    const auto& s = scalars[i];
    ParameterEstimate p;
    p.name = s.name;
    p.unit = s.unit;
    p.value = s.block[s.index];
    p.held = held.count(i) > 0;
    p.sigma = 0;
    if (!p.held && c.count(s.block))
      p.sigma = std::sqrt(std::max(0.0, c[s.block](s.index, s.index)));
    summary.parameters.push_back(p);
  }
}

void hold_solve_and_summarise(ceres::Problem& problem, const std::vector<ScalarRef>& scalars,
                              const std::set<int>& held,
                              const std::vector<ceres::ResidualBlockId>& reprojection,
                              double corner_sigma_px, int max_iterations, SolveSummary& summary) {
  hold_scalars(problem, scalars, held);
  summary.initial_rms_px = reprojection_rms_px(problem, reprojection, corner_sigma_px);
  solve(problem, max_iterations, summary);
  summary.rms_px = reprojection_rms_px(problem, reprojection, corner_sigma_px);
  fill_parameters(problem, scalars, held, summary);
}

}  // namespace dock6d::calibration
