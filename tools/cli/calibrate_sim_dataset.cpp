// `dock6d calibrate sim-dataset --build-seed N --out DIR [--world W] [--noise P]
// [--views V] [--seed S]`: a chain calibration dataset of the simulated robot
// as built (app/sim_calibration_dataset.hpp), for `dock6d calibrate chain`.
// Exit 0 written, 2 bad input.
#include <iostream>
#include <memory>

#include "app/sim_calibration_dataset.hpp"
#include "tools/cli/command.hpp"

namespace dock6d::cli {
namespace {

const Command sim_dataset_cmd{
    "calibrate sim-dataset",
    "A chain dataset (board images, joint angles) of the simulated robot of a build seed",
    [](CLI::App& sub) {
      auto o = std::make_shared<tools::SimDatasetOptions>();
      sub.add_option("--out", o->out, "the dataset folder to write")->required();
      sub.add_option("--build-seed", o->build_seed, "the robot (as `dock6d run --build-seed`)")
          ->check(seed_validator())
          ->required();
      sub.add_option("--world", o->world, "world file (default: the default world)");
      sub.add_option("--noise", o->noise,
                     "noise profile whose build errors are drawn (default hardware_built)");
      sub.add_option("--views", o->views, "images (default 25)")->check(CLI::Range(1, 1000));
      sub.add_option("--seed", o->seed,
                     "draws the board placement, the joint angles and the pixel noise (default 1)")
          ->check(seed_validator());
      return [o] {
        try {
          tools::write_sim_calibration_dataset(*o);
        } catch (const std::exception& e) {
          std::cerr << "dock6d calibrate sim-dataset: " << e.what() << "\n";
          return kExitBadInput;
        }
        std::cout << "wrote " << o->views << " views of build seed " << o->build_seed << " to "
                  << o->out << "\n";
        return kExitSuccess;
      };
    }};

}  // namespace
}  // namespace dock6d::cli
