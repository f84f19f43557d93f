// What the three calibration problems share around Ceres: naming each
// scalar of the parameter blocks, finding which of them the data cannot
// tell apart, holding them, the covariance, the reprojection RMS.
#pragma once

#include <ceres/ceres.h>

#include <cstddef>
#include <set>
#include <string>
#include <vector>

#include "calibration/solve_summary.hpp"

namespace dock6d::calibration {

// One scalar of a parameter block.
struct ScalarRef {
  double* block = nullptr;
  int block_size = 0;
  int index = 0;
  std::string name;
  std::string unit;
  double scale = 1;  // a typical size of its error, to compare columns fairly
};

// The DegenerateDataError of a problem (`problem`: "hand-eye calibration")
// whose board was found in `found` images (`without` without it), fewer
// than `needed`; `what` names the images ("poses", "views").
[[noreturn]] void throw_too_few_views(const std::string& what, const std::string& problem,
                                      std::size_t found, std::size_t without, int needed);
// The DegenerateDataError of a pose problem whose `part` ("end effector")
// turns `spread_deg` (RMS) about its second axis, less than `needed_deg`.
[[noreturn]] void throw_too_little_rotation(const std::string& problem, const std::string& part,
                                            double spread_deg, double needed_deg);

// Names for a 6-vector pose correction block: prefix.rx .. prefix.tz.
void add_pose_scalars(std::vector<ScalarRef>& out, double* block, const std::string& prefix,
                      double rot_scale_rad, double trans_scale_m);
// Names for an intrinsics block (fx fy cx cy k1 k2 p1 p2 k3).
void add_intrinsics_scalars(std::vector<ScalarRef>& out, double* block);

// The scalars (indices into `scalars`, listed in the order they are to be
// kept) that the residual blocks' Jacobian at the current values cannot
// tell apart from the ones before them: a column whose part outside the
// span of the earlier kept columns is below `relative_tolerance` of its
// norm. `scalars` must be in keep-first order.
std::vector<int> dependent_scalars(ceres::Problem& problem, const std::vector<ScalarRef>& scalars,
                                   const std::vector<ceres::ResidualBlockId>& residuals,
                                   double relative_tolerance);

// Holds the given scalars at their current values (SubsetManifold, or a
// constant block when all of it is held) and the listed `constant` scalars.
void hold_scalars(ceres::Problem& problem, const std::vector<ScalarRef>& scalars,
                  const std::set<int>& held);

// Runs the solver and fills status, iterations, message.
void solve(ceres::Problem& problem, int max_iterations, SolveSummary& summary);

// RMS corner distance (px) over `residuals`, each 8 whitened residuals of
// 4 corners with noise `sigma_px`.
double reprojection_rms_px(ceres::Problem& problem,
                           const std::vector<ceres::ResidualBlockId>& residuals, double sigma_px);

// Fills summary.parameters from the covariance of the problem's free
// scalars (values are the blocks' current values). On a covariance failure
// the sigmas are NaN and the message says so.
void fill_parameters(ceres::Problem& problem, const std::vector<ScalarRef>& scalars,
                     const std::set<int>& held, SolveSummary& summary);

// The common end of every calibration solve: holds `held`, solves, and
// fills the summary's RMS reprojection before and after (over
// `reprojection`, corner noise `corner_sigma_px`) and the free parameters'
// sigmas.
void hold_solve_and_summarise(ceres::Problem& problem, const std::vector<ScalarRef>& scalars,
                              const std::set<int>& held,
                              const std::vector<ceres::ResidualBlockId>& reprojection,
                              double corner_sigma_px, int max_iterations, SolveSummary& summary);

}  // namespace dock6d::calibration
