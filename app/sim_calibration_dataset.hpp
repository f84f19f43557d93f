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

namespace dock6d::tools {

struct SimDatasetOptions {
  std::string world;                     // world file; empty: the default
  std::string noise = "hardware_built";  // a profile of the world file with build errors
  std::uint64_t build_seed = 1;          // the robot
  int views = 25;                        // images (20-30 give the accuracy)
  std::uint64_t seed = 1;                // draws the board placement, the poses, the pixel noise
  std::string out;                       // the dataset folder (created)
};

// Writes the folder. Throws std::runtime_error (a world file error, a
// profile without build errors, too few poses that see the board).
void write_sim_calibration_dataset(const SimDatasetOptions& options);

}  // namespace dock6d::tools
