// `dock6d calibrate hand-eye|chain|intrinsics --data DIR [--chain C.yaml]
// --out calibration.yaml`: offline calibration from a dataset folder
// (formats: calibration/README.md). The work is calibration/calibrate_command.
#include <iostream>
#include <memory>

#include "calibration/calibrate_command.hpp"
#include "tools/cli/command.hpp"

namespace dock6d::cli {
namespace {

Setup calibrate_setup(const std::string& mode) {
  return [mode](CLI::App& sub) {
    auto req = std::make_shared<calibration::CalibrateRequest>();
    req->mode = mode;
    sub.add_option("--data", req->data_dir,
                   "dataset folder (camera.yaml, board.yaml, poses.yaml, the images)")
        ->required();
    if (mode == "chain")
      sub.add_option("--chain", req->chain_path, "the chain file the joint angles belong to")
          ->required();
    auto* out = sub.add_option("--out", req->out_path, "calibration.yaml to write (atomically)");
    if (mode != "intrinsics") out->required();
    if (mode == "hand-eye")
      sub.add_flag("--refine-intrinsics", req->refine_intrinsics,
                   "refine camera.yaml's intrinsics jointly (default: hold them)");
    return [req] { return calibration::run_calibrate(*req, std::cout, std::cerr); };
  };
}

const Command hand_eye_cmd{"calibrate hand-eye",
                           "Camera-to-end-effector from images and base_T_ee poses",
                           calibrate_setup("hand-eye")};
const Command chain_cmd{"calibrate chain",
                        "Joint offsets, connections and camera mount from images and joint angles",
                        calibrate_setup("chain")};
const Command intrinsics_cmd{"calibrate intrinsics",
                             "Camera intrinsics from tag-board images (prints them without --out)",
                             calibrate_setup("intrinsics")};

}  // namespace
}  // namespace dock6d::cli
