// `dock6d calibrate` (see calibrate_command.hpp).
#include "calibration/calibrate_command.hpp"

#include <fmt/format.h>

#include <filesystem>

#include "calibration/board_detection.hpp"
#include "calibration/calibration_error.hpp"
#include "calibration/calibration_file.hpp"
#include "calibration/chain_calibration.hpp"
#include "calibration/dataset.hpp"
#include "calibration/hand_eye.hpp"
#include "calibration/intrinsics_calibration.hpp"
#include "world/model/chain_io.hpp"

namespace dock6d::calibration {
namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailed = 1;
constexpr int kExitBadInput = 2;

void print_summary(const SolveSummary& s, std::ostream& out) {
  out << fmt::format(
      "status {} after {} iterations; RMS reprojection {:.3f} px (start {:.3f} px); "
      "{} views, {} corners\n",
      s.status, s.iterations, s.rms_px, s.initial_rms_px, s.views, s.corners);
  for (const auto& h : s.held) out << "held: " << h << "\n";
  for (const auto& i : s.skipped_images) out << "skipped (no board tag found): " << i << "\n";
  for (const auto& p : s.parameters)
    if (!p.held)
      out << fmt::format("  {:<34} {:>14.6g} +- {:<10.3g} {}\n", p.name, p.value, p.sigma, p.unit);
}

void check_output_folder(const std::string& path) {
  if (path.empty()) return;
  const auto parent = std::filesystem::absolute(path).parent_path();
  if (!std::filesystem::is_directory(parent))
    throw DataError(path + ":1:1: the folder " + parent.string() +
                    " does not exist, expected an existing folder for the output");
}

int finish(const SolveSummary& s, const std::string& text, const std::string& out_path,
           std::ostream& out, std::ostream& err) {
  print_summary(s, out);
  if (!s.usable) {
    err << "calibration failed: " << s.status << ": " << s.message << " (nothing written)\n";
    return kExitFailed;
  }
  if (out_path.empty()) {
    out << text;
  } else {
    write_file_atomically(out_path, text);
    out << "wrote " << out_path << "\n";
  }
  return kExitOk;
}

BoardObservations observations(const Dataset& d) {
  BoardObservations obs = detect_board(d);
  if (obs.views.empty())
    throw DegenerateDataError(fmt::format(
        "the board is not in the images: no tag of board.yaml ({} tags, family {}) was found in "
        "any of the {} images of {}",
        d.board.tags.size(), d.board.family, d.poses.size(), d.dir));
  return obs;
}

}  // namespace

int run_calibrate(const CalibrateRequest& r, std::ostream& out, std::ostream& err) {
  try {
    check_output_folder(r.out_path);
    if (r.mode == "intrinsics") {
      const Dataset d = read_dataset(r.data_dir, PoseKind::kNone);
      const IntrinsicsResult res = calibrate_intrinsics(observations(d), d.camera);
      return finish(res.summary, calibration_yaml(res), r.out_path, out, err);
    }
    if (r.out_path.empty()) {
      err << "calibrate " << r.mode << ": --out is required\n";
      return kExitBadInput;
    }
    if (r.mode == "hand-eye") {
      const Dataset d = read_dataset(r.data_dir, PoseKind::kEndEffector);
      HandEyeOptions o;
      o.refine_intrinsics = r.refine_intrinsics;
      const HandEyeResult res =
          calibrate_hand_eye(observations(d), end_effector_poses(d), d.camera, o);
      return finish(res.summary, calibration_yaml(res), r.out_path, out, err);
    }
    if (r.mode == "chain") {
      if (r.chain_path.empty()) {
        err << "calibrate chain: --chain CHAIN.yaml is required\n";
        return kExitBadInput;
      }
      const world::model::Chain chain = world::model::load_chain(r.chain_path);
      const Dataset d = read_dataset(r.data_dir, PoseKind::kJoints);
      for (std::size_t i = 0; i < d.poses.size(); ++i)
        if (d.poses[i].joints_rad.size() != chain.dof())
          throw DataError(fmt::format(
              "{}poses[{}].joints_rad has {} angles, expected {} (the joints of chain '{}' in "
              "{}): the dataset was recorded with another chain",
              d.poses[i].where, i, d.poses[i].joints_rad.size(), chain.dof(), chain.name,
              r.chain_path));
      const ChainCalibrationResult res = calibrate_chain_dataset(chain, d, observations(d));
      return finish(res.summary, calibration_yaml(res, chain), r.out_path, out, err);
    }
    err << "calibrate: unknown mode '" << r.mode << "', expected hand-eye, chain or intrinsics\n";
    return kExitBadInput;
  } catch (const DataError& e) {
    err << e.what() << "\n";
  } catch (const DegenerateDataError& e) {
    err << r.data_dir << ": " << e.what() << "\n";
  } catch (const world::model::ModelError& e) {
    err << e.what() << "\n";
  } catch (const std::invalid_argument& e) {
    err << e.what() << "\n";
  }
  return kExitBadInput;
}

}  // namespace dock6d::calibration
