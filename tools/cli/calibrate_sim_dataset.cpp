// `dock6d calibrate sim-dataset --build-seed N --out DIR [--world W] [--noise P]
// [--views V] [--seed S]`: a chain calibration dataset of the simulated robot
// as built (app/sim_calibration_dataset.hpp), for `dock6d calibrate chain`.
// Exit 0 written, 2 bad input.
// `dock6d calibrate check --calibration FILE --build-seed N [--data DIR]
// [--world W] [--noise P]`: that robot's chain calibration against its drawn
// build (ground truth, an evaluator), one line of figures. Exit 0, 2 bad input.
#include <fmt/format.h>

#include <functional>
#include <iostream>
#include <memory>
#include <string>

#include "app/sim_calibration_dataset.hpp"
#include "tools/cli/command.hpp"

namespace dock6d::cli {
namespace {

// The robot a command is about: --build-seed (required), --world, --noise.
void add_build_seed(CLI::App& sub, tools::SimBuildOptions& o, const std::string& help) {
  sub.add_option("--build-seed", o.build_seed, help)->check(seed_validator())->required();
}
void add_world_and_noise(CLI::App& sub, tools::SimBuildOptions& o, const std::string& noise_help) {
  sub.add_option("--world", o.world, "world file (default: the default world)");
  sub.add_option("--noise", o.noise, noise_help);
}

// Runs f(); what it throws is bad input: "dock6d <command>: <what>", exit 2.
int bad_input_on_throw(const std::string& command, const std::function<int()>& f) {
  try {
    return f();
  } catch (const std::exception& e) {
    std::cerr << "dock6d " << command << ": " << e.what() << "\n";
    return kExitBadInput;
  }
}

const Command sim_dataset_cmd{
    "calibrate sim-dataset",
    "A chain dataset (board images, joint angles) of the simulated robot of a build seed",
    [](CLI::App& sub) {
      auto o = std::make_shared<tools::SimDatasetOptions>();
      sub.add_option("--out", o->out, "the dataset folder to write")->required();
      add_build_seed(sub, *o, "the robot (as `dock6d run --build-seed`)");
      add_world_and_noise(sub, *o,
                          "noise profile whose build errors are drawn (default hardware_built)");
      sub.add_option("--views", o->views, "images (default 25)")->check(CLI::Range(1, 1000));
      sub.add_option("--seed", o->seed,
                     "draws the board placement, the joint angles and the pixel noise (default 1)")
          ->check(seed_validator());
      return [o] {
        return bad_input_on_throw("calibrate sim-dataset", [&] {
          tools::write_sim_calibration_dataset(*o);
          std::cout << "wrote " << o->views << " views of build seed " << o->build_seed << " to "
                    << o->out << "\n";
          return kExitSuccess;
        });
      };
    }};

const Command check_cmd{
    "calibrate check",
    "A chain calibration of the simulated robot of a build seed against its drawn build",
    [](CLI::App& sub) {
      auto o = std::make_shared<tools::BuildCheckOptions>();
      sub.add_option("--calibration", o->calibration, "the chain calibration.yaml")->required();
      add_build_seed(sub, *o, "the robot it was made for");
      sub.add_option("--data", o->data,
                     "its dataset folder (with gear play: which joints rested on one side)");
      add_world_and_noise(sub, *o,
                          "noise profile the robot was built with (default hardware_built)");
      return [o] {
        return bad_input_on_throw("calibrate check", [&] {
          const tools::BuildCheck c = tools::check_calibration_against_build(*o);
          std::string held;
          for (int j : c.held_joints) held += (held.empty() ? "" : ",") + std::to_string(j);
          std::cout << fmt::format(
              "build seed {}: camera mount {:.3f} deg {:.3f} mm (nominal {:.3f} deg {:.3f} mm), "
              "worst joint offset {:.3f} deg (held {}), worst connection {:.3f} mm {:.3f} deg, "
              "fx {:+.2f} fy {:+.2f} cx {:+.2f} cy {:+.2f} px k1 {:+.4f} (max {:.2f} px), rms "
              "{:.3f} px\n",
              o->build_seed, c.mount_deg, c.mount_mm, c.nominal_mount_deg, c.nominal_mount_mm,
              c.offset_max_deg, held, c.connection_max_mm, c.connection_max_deg, c.fx_px, c.fy_px,
              c.cx_px, c.cy_px, c.k1, c.intrinsics_max_px, c.rms_px);
          return kExitSuccess;
        });
      };
    }};

}  // namespace
}  // namespace dock6d::cli
