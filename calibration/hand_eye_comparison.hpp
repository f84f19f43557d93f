// dock6d's hand-eye calibration against the five closed forms of
// cv::calibrateHandEye (Tsai, Park, Horaud, Andreff, Daniilidis) on the
// same synthetic data with known truth (synthetic_dataset.hpp): exact
// robot poses, and poses with robot error. What `dock6d bench calibration`
// prints and tests/calibration/hand_eye_comparison_test checks.
//
// Each seed is a scene (make_hand_eye_scene). Corners are either projected
// exactly plus Gaussian noise, or rendered and detected (rendered = true).
// Every method gets the same corners and intrinsics (the true ones);
// OpenCV's methods get each view's board pose by PnP from those corners.
#pragma once

#include <cmath>
#include <string>
#include <vector>

namespace dock6d::calibration {

struct HandEyeComparisonOptions {
  int seeds = 10;
  int first_seed = 1;
  int views = 25;
  double corner_sigma_px = 0.3;               // projected corners: noise added
  double robot_translation_sigma_m = 0.5e-3;  // the noisy poses' error, per axis
  double robot_rotation_sigma_rad = 0.05 * M_PI / 180;
  bool rendered = false;  // render the images and detect the corners instead
};

// One method's errors on each seed (deg and mm), exact and noisy poses.
struct HandEyeComparisonRow {
  std::string method;
  std::vector<double> rotation_exact_deg, translation_exact_mm;
  std::vector<double> rotation_noisy_deg, translation_noisy_mm;
};

// Rows: "dock6d", "dock6d, poses trusted" (no robot pose error modelled),
// then the five OpenCV methods.
std::vector<HandEyeComparisonRow> compare_hand_eye(const HandEyeComparisonOptions& options);

// A markdown table: method, then median, max and RMS of each error column.
std::string hand_eye_table_markdown(const std::vector<HandEyeComparisonRow>& rows);

double median_of(std::vector<double> v);
double max_of(const std::vector<double>& v);
double rms_of(const std::vector<double>& v);

}  // namespace dock6d::calibration
