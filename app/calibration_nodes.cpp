// solve_calibration; see calibration_nodes.hpp.
#include "app/calibration_nodes.hpp"

#include <fmt/format.h>

#include <filesystem>

#include "calibration/board_detection.hpp"
#include "calibration/calibration_error.hpp"
#include "calibration/calibration_file.hpp"
#include "calibration/chain_calibration.hpp"
#include "skills/nodes/calibration_views.hpp"

namespace dock6d::tools {
namespace {

namespace fs = std::filesystem;
using exec::Status;

constexpr const char* kCalibrationFailed = "calibration_failed";

class SolveCalibration final : public exec::SyncActionNode {
 public:
  struct Options {
    std::string dataset = "dataset";
    std::string file = "calibration.yaml";
    int min_views = 10;
    double max_rms_px = 2.0;
  };

  // The node type: its parameters with Options{} as their defaults.
  static exec::NodeType node_type() {
    const Options d{};
    exec::NodeType t(
        "solve_calibration", exec::NodeKind::kAction,
        "Writes the recorded views as a calibration dataset folder into the run's --out folder, "
        "solves the chain calibration on it (joint zero offsets, connections, camera mount, "
        "board pose, intrinsics; calibration/README.md) and writes calibration.yaml there; "
        "FAILURE calibration_failed when the data or the solve is not good enough");
    t.input<skills::CalibrationViews>("views", "the views record_calibration_views left");
    t.input<std::string>("dataset", d.dataset, "the dataset folder, inside the run's --out folder");
    t.input<std::string>("file", d.file, "the calibration file, inside the run's --out folder");
    t.input<int>("min_views", d.min_views, "fewer views with the board: FAILURE");
    t.at_least(1);
    t.input<double>("max_rms_px", d.max_rms_px,
                    "a final RMS corner reprojection above this: FAILURE (nothing written)");
    t.greater_than(0);
    t.returns({kCalibrationFailed, "no_output"});
    return t;
  }
  static Options read(const exec::NodeArgs& a) {
    Options o;
    o.dataset = a.literal<std::string>("dataset");
    o.file = a.literal<std::string>("file");
    o.min_views = a.literal<int>("min_views");
    o.max_rms_px = a.literal<double>("max_rms_px");
    return o;
  }

  SolveCalibration(exec::NodeArgs& a, skills::SkillContext& skills, CalibrationRunContext& run,
                   const Options& o)
      : SyncActionNode(a),
        skills_(skills),
        run_(run),
        o_(o),
        views_(a.input<skills::CalibrationViews>("views")) {}

 private:
  Status run() override {
    if (run_.out_dir.empty())
      return fail("no_output",
                  "solve_calibration writes its dataset and calibration.yaml into the run's "
                  "output folder: give --out DIR");
    if (!run_.board)
      return fail(kCalibrationFailed, "the world has no calibration board (calibration_board)");
    const skills::CalibrationViews& v = views_.get();
    const world::model::Chain& chain = skills_.robot().chain();
    if (v.dof != chain.dof())
      return fail(
          kCalibrationFailed,
          fmt::format("the views have {} joint angles, the arm {} joints", v.dof, chain.dof()));
    const std::string dir = (fs::path(run_.out_dir) / o_.dataset).string();
    const std::string file = (fs::path(run_.out_dir) / o_.file).string();
    try {
      {
        std::error_code ec;
        fs::remove_all(dir, ec);  // a dataset of an earlier run must not mix with this one
        calibration::DatasetWriter w(dir, v.camera, *run_.board);
        if (v.has_pivot) w.set_base_pivot({.point_m = v.pivot_point_m, .axis = v.pivot_axis});
        // The rig's pivot is vertical (its data sheet): gravity is along it.
        if (v.has_pivot && v.approach_side != 0)
          w.set_gear_play({.gravity_m_s2 = -9.81 * v.pivot_axis.normalized(),
                           .unloaded_torque_nm = 0.03,
                           .approach_side = v.approach_side,
                           .approach_against_load = v.approach_against_load});
        for (const auto& view : v.views) w.add_view(view.image, view.joints_rad);
        w.finish();
      }
      // Solved from the files, exactly as `dock6d calibrate chain --data DIR` does.
      const calibration::Dataset d = calibration::read_dataset(dir, calibration::PoseKind::kJoints);
      const calibration::BoardObservations obs = calibration::detect_board(d);
      if (static_cast<int>(obs.views.size()) < o_.min_views)
        return fail(kCalibrationFailed,
                    fmt::format("the board is in {} of the {} views, expected at least {}",
                                obs.views.size(), d.poses.size(), o_.min_views));
      calibration::ChainCalibrationOptions co;
      co.base_pivot = d.base_pivot;
      co.gear_play = d.gear_play;
      const calibration::ChainCalibrationResult r =
          calibration::calibrate_chain(chain, obs, calibration::joint_angles(d), d.camera, co);
      const calibration::SolveSummary& s = r.summary;
      if (!s.usable)
        return fail(kCalibrationFailed,
                    fmt::format("the solve gave no usable answer: {}: {}", s.status, s.message));
      if (s.rms_px > o_.max_rms_px)
        return fail(kCalibrationFailed,
                    fmt::format("RMS corner reprojection {:.3f} px after the solve, expected at "
                                "most {:.3f} px (nothing written)",
                                s.rms_px, o_.max_rms_px));
      calibration::write_file_atomically(file, calibration::calibration_yaml(r, chain));
      context().log("info", *this,
                    fmt::format("{} views, RMS {:.3f} px (start {:.3f} px), {} parameters held; "
                                "wrote {}",
                                s.views, s.rms_px, s.initial_rms_px, s.held.size(), file));
      return Status::kSuccess;
    } catch (const calibration::DegenerateDataError& e) {
      return fail(kCalibrationFailed, e.what());
    } catch (const calibration::DataError& e) {
      return fail(kCalibrationFailed, e.what());
    } catch (const std::runtime_error& e) {
      return fail(kCalibrationFailed, e.what());
    }
  }

  skills::SkillContext& skills_;
  CalibrationRunContext& run_;
  const Options o_;
  exec::Input<skills::CalibrationViews> views_;
};

}  // namespace

void register_calibration_nodes(exec::Registry& registry, skills::SkillContext& skills,
                                CalibrationRunContext& run) {
  exec::NodeType t = SolveCalibration::node_type();
  t.factory([&skills, &run](exec::NodeArgs& a) -> std::unique_ptr<exec::Node> {
    return std::make_unique<SolveCalibration>(a, skills, run, SolveCalibration::read(a));
  });
  registry.add(std::move(t));
}

CalibrationRunContext& unbound_calibration_context() {
  static CalibrationRunContext context;
  return context;
}

}  // namespace dock6d::tools
