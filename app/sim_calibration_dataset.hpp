// A chain calibration dataset of the simulated robot as built (`dock6d
// calibrate sim-dataset`): what the calibration mission would record, made
// without running it. The world file and the noise profile's build errors,
// drawn from the build seed exactly as `dock6d run --build-seed N` draws
// them (the sim's BuildTruth), give the true camera mount, connections,
// joint zero offsets and intrinsics; a tag board (calibration/
// synthetic_dataset.hpp's default layout) lies under the hanging arm's
// camera; the arm's reported joint angles are drawn until the board is in
// view; each view is rendered through the true camera with its lens
// distortion and pixel noise. The folder is the dataset format of
// calibration/README.md (camera.yaml holds the world file's nominal
// intrinsics, poses.yaml the reported joints_rad), so
//
//   dock6d calibrate sim-dataset --noise hardware_built --build-seed 5 --out data5
//   dock6d calibrate chain --data data5 --chain world/data/arm_2modules.yaml --out cal5.yaml
//   dock6d run missions/dock.yaml --noise hardware_built --build-seed 5 --calibration cal5.yaml ...
//
// calibrates the robot that run docks with. Ground truth is used here only
// to make the images, as the world would; the solve sees the images and
// the reported angles.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "app/evaluator.hpp"

namespace dock6d::tools {

// The simulated robot of a build seed: its errors drawn from a noise profile
// of the world file (one with build errors).
struct SimBuildOptions {
  std::string world;                     // world file; empty: the default
  std::string noise = "hardware_built";  // a profile of the world file with build errors
  std::uint64_t build_seed = 1;          // the robot
};

struct SimDatasetOptions : SimBuildOptions {
  int views = 25;          // images (20-30 give the accuracy)
  std::uint64_t seed = 1;  // draws the board placement, the poses, the pixel noise
  std::string out;         // the dataset folder (created)
};

// Writes the folder. Throws std::runtime_error (a world file error, a
// profile without build errors, too few poses that see the board).
void write_sim_calibration_dataset(const SimDatasetOptions& options);

// `dock6d calibrate check`: a chain calibration.yaml against the drawn build
// of the simulated robot it was made for (an evaluator: ground truth).
struct BuildCheckOptions : SimBuildOptions {
  std::string calibration;  // the chain calibration.yaml
  std::string data;         // its dataset folder (the sides of the gear play); may be empty
};

// Errors (calibrated - true) in the solve's parameterisation: each held
// joint offset folded into what absorbs it (calibration/README.md,
// fold_held_offsets), and, with gear play, the half play of a joint whose
// link rested on the same side s in every view (its play held) part of its
// offset (s times the sim's half play: the side its load holds it on when
// docking too).
struct BuildCheck : IntrinsicsError {  // the calibration's intrinsics against the true ones
  double mount_deg = 0, mount_mm = 0;  // camera mount
  double nominal_mount_deg = 0, nominal_mount_mm = 0;    // the nominal mount, the same way
  double offset_max_deg = 0;                             // worst estimated (not held) joint offset
  std::vector<double> offset_deg;                        // per joint (0 where held)
  double connection_max_deg = 0, connection_max_mm = 0;  // worst connection
  double rms_px = 0;
  std::vector<int> held_joints;  // offsets held by the solve
};
// Throws std::runtime_error (files, a profile without build errors) or
// calibration::DataError.
BuildCheck check_calibration_against_build(const BuildCheckOptions& options);

}  // namespace dock6d::tools
