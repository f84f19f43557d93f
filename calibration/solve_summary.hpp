// What every calibration solve returns besides its estimate (Ceres'
// Solver::Summary, reduced to what a user of the calibration needs).
#pragma once

#include <string>
#include <vector>

namespace dock6d::calibration {

// One estimated scalar: its value, its standard deviation from Ceres'
// covariance (assuming corner noise of the options' corner_sigma_px), and
// whether the data left it undetermined so that it was held at its start.
struct ParameterEstimate {
  std::string name;  // e.g. "fx", "ee_T_camera.rx", "joint_offset[2]"
  std::string unit;  // "px", "rad", "m", ""
  double value = 0;  // for pose corrections: the correction from the start
  double sigma = 0;  // 0 when held
  bool held = false;
};

struct SolveSummary {
  bool usable = false;  // the solver converged (or stopped with a usable answer)
  std::string status;   // Ceres' termination type: CONVERGENCE, NO_CONVERGENCE, FAILURE
  std::string message;  // Ceres' message, or why the result is not usable
  int iterations = 0;
  double initial_rms_px = 0;  // corner reprojection RMS at the start (px)
  double rms_px = 0;          // ... at the solution
  int views = 0;              // images used
  int corners = 0;            // corners used
  std::vector<ParameterEstimate> parameters;
  // Parameters held at their start, each "name: reason".
  std::vector<std::string> held;
  // Images in which no board tag was found (not used).
  std::vector<std::string> skipped_images;

  // The estimate called `name`, or nullptr.
  const ParameterEstimate* find(const std::string& name) const {
    for (const auto& p : parameters)
      if (p.name == name) return &p;
    return nullptr;
  }
};

}  // namespace dock6d::calibration
