// dock6d's hand-eye calibration against OpenCV's (see hand_eye_comparison.hpp).
#include "calibration/hand_eye_comparison.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <random>

#include "calibration/board_detection.hpp"
#include "calibration/camera_model.hpp"
#include "calibration/hand_eye.hpp"
#include "calibration/intrinsics_calibration.hpp"
#include "calibration/synthetic_dataset.hpp"
#include "skills/vision/tag_detector.hpp"

namespace dock6d::calibration {

double median_of(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double rms_of(const std::vector<double>& v) {
  double ss = 0;
  for (double x : v) ss += x * x;
  return v.empty() ? 0 : std::sqrt(ss / double(v.size()));
}

double max_of(const std::vector<double>& v) {
  return v.empty() ? 0 : *std::max_element(v.begin(), v.end());
}

std::vector<HandEyeComparisonRow> compare_hand_eye(const HandEyeComparisonOptions& o) {
  const std::vector<std::pair<std::string, int>> cv_methods = {
      {"OpenCV Tsai", cv::CALIB_HAND_EYE_TSAI},
      {"OpenCV Park", cv::CALIB_HAND_EYE_PARK},
      {"OpenCV Horaud", cv::CALIB_HAND_EYE_HORAUD},
      {"OpenCV Andreff", cv::CALIB_HAND_EYE_ANDREFF},
      {"OpenCV Daniilidis", cv::CALIB_HAND_EYE_DANIILIDIS}};
  std::vector<HandEyeComparisonRow> rows(2 + cv_methods.size());
  rows[0].method = "dock6d";
  rows[1].method = "dock6d, poses trusted";
  for (std::size_t i = 0; i < cv_methods.size(); ++i) rows[2 + i].method = cv_methods[i].first;

  for (int seed = o.first_seed; seed < o.first_seed + o.seeds; ++seed) {
    const HandEyeScene scene = make_hand_eye_scene(static_cast<std::uint64_t>(seed), o.views);
    std::mt19937_64 rng(1000003ull * seed + 17);
    // The corners every method uses.
    BoardObservations obs;
    if (o.rendered) {
      const BoardRenderer renderer(scene.board, scene.camera);
      skills::vision::TagDetector detector(calibration_detector_options(scene.board), scene.camera);
      for (int i = 0; i < o.views; ++i) {
        const cv::Mat img = renderer.render(scene.camera_T_board(i), unsigned(seed * 1000 + i));
        BoardView v = detect_board_view(detector, scene.board, img, i);
        if (!v.tags.empty()) obs.views.push_back(v);
      }
    } else {
      for (int i = 0; i < o.views; ++i) {
        BoardView v = project_board(scene.board, scene.camera, scene.camera_T_board(i), i);
        add_corner_noise(v, o.corner_sigma_px, rng);
        obs.views.push_back(v);
      }
    }
    std::vector<Pose> noisy;
    for (const auto& e : scene.base_T_ee)
      noisy.push_back(
          perturb_pose(e, o.robot_rotation_sigma_rad, o.robot_translation_sigma_m, rng));
    std::vector<Pose> cam_T_board;
    for (const auto& v : obs.views) cam_T_board.push_back(board_pose_pnp(v, scene.camera));

    for (int noisy_poses = 0; noisy_poses < 2; ++noisy_poses) {
      const std::vector<Pose>& all = noisy_poses ? noisy : scene.base_T_ee;
      std::vector<Pose> ee;
      for (const auto& v : obs.views) ee.push_back(all[v.pose_index]);
      auto record = [&](HandEyeComparisonRow& row, const Pose& x) {
        const double r = rotation_error_rad(x, scene.ee_T_camera) * 180 / M_PI;
        const double t = translation_error_m(x, scene.ee_T_camera) * 1e3;
        (noisy_poses ? row.rotation_noisy_deg : row.rotation_exact_deg).push_back(r);
        (noisy_poses ? row.translation_noisy_mm : row.translation_exact_mm).push_back(t);
      };
      HandEyeOptions he;
      he.corner_sigma_px = o.corner_sigma_px;
      he.robot_translation_sigma_m = o.robot_translation_sigma_m;
      he.robot_rotation_sigma_rad = o.robot_rotation_sigma_rad;
      record(rows[0], calibrate_hand_eye(obs, all, scene.camera, he).ee_T_camera);
      he.model_robot_pose_error = false;
      record(rows[1], calibrate_hand_eye(obs, all, scene.camera, he).ee_T_camera);
      for (std::size_t m = 0; m < cv_methods.size(); ++m)
        record(rows[2 + m], opencv_hand_eye(ee, cam_T_board, cv_methods[m].second));
    }
  }
  return rows;
}

std::string hand_eye_table_markdown(const std::vector<HandEyeComparisonRow>& rows) {
  std::string s =
      "| method | exact poses: rotation deg (median / max / RMS) | translation mm (median / max / "
      "RMS) | noisy poses: rotation deg (median / max / RMS) | translation mm (median / max / RMS) "
      "|\n"
      "|---|---|---|---|---|\n";
  auto cell = [](const std::vector<double>& v, const char* f) {
    return fmt::format(fmt::runtime(f), median_of(v), max_of(v), rms_of(v));
  };
  for (const auto& r : rows)
    s += "| " + r.method + " | " + cell(r.rotation_exact_deg, "{:.4f} / {:.4f} / {:.4f}") + " | " +
         cell(r.translation_exact_mm, "{:.3f} / {:.3f} / {:.3f}") + " | " +
         cell(r.rotation_noisy_deg, "{:.4f} / {:.4f} / {:.4f}") + " | " +
         cell(r.translation_noisy_mm, "{:.3f} / {:.3f} / {:.3f}") + " |\n";
  return s;
}

}  // namespace dock6d::calibration
