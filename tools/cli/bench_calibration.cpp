// `dock6d bench calibration [--seeds N] [--views N] [--rendered]`: dock6d's
// hand-eye calibration against the five methods of cv::calibrateHandEye on
// the same synthetic data with known truth, exact robot poses and poses
// with 0.5 mm / 0.05 deg error (per axis); a markdown table of the camera
// mount's rotation and translation errors over the seeds.
#include <iostream>
#include <memory>

#include "calibration/hand_eye_comparison.hpp"
#include "tools/cli/command.hpp"

namespace dock6d::cli {
namespace {

const Command bench_calibration_cmd{
    "bench calibration", "Hand-eye accuracy: dock6d against OpenCV's five closed forms",
    [](CLI::App& sub) {
      auto o = std::make_shared<calibration::HandEyeComparisonOptions>();
      sub.add_option("--seeds", o->seeds, "scenes (seeds first-seed, first-seed+1, ...)")
          ->check(CLI::Range(1, 1000));
      sub.add_option("--first-seed", o->first_seed, "first scene seed");
      sub.add_option("--views", o->views, "poses a scene")->check(CLI::Range(5, 200));
      sub.add_flag("--rendered", o->rendered,
                   "render the images and detect the corners (default: projected corners + "
                   "0.3 px noise)");
      return [o] {
        const auto rows = calibration::compare_hand_eye(*o);
        std::cout << "hand-eye, " << o->seeds << " seeds x " << o->views << " views, "
                  << (o->rendered ? "rendered images, detected corners"
                                  : "projected corners + 0.3 px noise")
                  << "; noisy poses: 0.5 mm / 0.05 deg per axis\n\n"
                  << calibration::hand_eye_table_markdown(rows);
        return kExitSuccess;
      };
    }};

}  // namespace
}  // namespace dock6d::cli
