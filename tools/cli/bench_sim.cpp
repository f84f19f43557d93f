// `dock6d bench sim [--world W.yaml] [--csv]`: the cost of the simulated
// world on one core.
//
// - physics_real_time_factor: simulated seconds per CPU second of the full
//   rig at the world's fixed step (dWorldStep), with the reaction wheel
//   jumping and the arm moving, camera exposures snapshotted but not
//   rendered. Its peer in the same run: the same with dWorldQuickStep.
// - physics_with_camera_real_time_factor: the same with every 15 fps frame
//   rendered (what a mission run costs).
// - render_ms_per_frame: one camera frame (640x480 by default) rendered,
//   ideal profile; _hardware_like adds blur, exposure and pixel noise.
// - detect_ms_per_frame: the AprilTag detector (tag36h11, decimate 1) on
//   such a frame, grey conversion included (the peer of the renderer).
// - mission_real_time_factor: one fixed whole mission (missions/dock.yaml,
//   Table I's C-4 at its own seed, hardware_like noise: search, centring,
//   locating, planning, docking, lifting, with the trace and telemetry
//   written), simulated seconds over wall seconds; _cpu the same over the
//   process's CPU seconds, the figure to set beside the physics-only ratio
//   (mission_share_of_physics_speed = the _cpu ratio over
//   physics_real_time_factor). --skip-mission leaves these rows out.
// Times are thread CPU time (the machine is shared) except where named;
// per-frame figures are medians.
#include <fmt/format.h>

extern "C" {
#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
}

#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "app/mission_run.hpp"
#include "app/provenance.hpp"
#include "tools/cli/command.hpp"
#include "world/sim/camera_renderer.hpp"
#include "world/sim/sim_world.hpp"

namespace {

namespace sim = dock6d::world::sim;

struct Options {
  std::string world = sim::default_world_path();
  bool csv = false;
  double sim_seconds = 20;
  int frames = 150;
  bool skip_mission = false;
  std::string mission_noise = "hardware_like";
};

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + ts.tv_nsec * 1e-9;
}

double process_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + ts.tv_nsec * 1e-9;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

// A busy run: wheel jumps up and ramps down, the arm waves its joints.
double physics_rtf(const sim::WorldOptions& opt, double sim_seconds, bool render) {
  auto w = sim::SimWorld::create(opt);
  const Eigen::VectorXd q0 = w->true_joint_positions();
  const double t0 = thread_cpu_s();
  double t = 0;
  int tick = 0;
  while (t < sim_seconds) {
    const double phase = std::fmod(t, 4.0);
    w->command_wheel_speed(phase < 2.0 ? 20.0 : 20.0 - 5.0 * (phase - 2.0));
    if (tick % 10 == 0) {
      Eigen::VectorXd q = q0;
      q[0] += 0.3 * std::sin(0.5 * t);
      q[4] += 0.5 * std::sin(0.3 * t);
      w->command_joints(q, 0.5);
    }
    w->wait(0.01);
    if (render) (void)w->camera_frame();
    t += 0.01;
    ++tick;
  }
  return w->now() / (thread_cpu_s() - t0);
}

struct MissionTimes {
  double sim_s = 0, wall_s = 0, cpu_s = 0;
};

// The fixed C-4 run, as `dock6d run` makes it (files written to a scratch
// folder, removed after). Throws when the run does not end in success or
// failure.
MissionTimes mission_times(const Options& o) {
  namespace fs = std::filesystem;
  const fs::path data = dock6d::tools::data_dir();
  const fs::path out =
      fs::temp_directory_path() / fmt::format("dock6d-bench-sim-{}", static_cast<long>(getpid()));
  dock6d::tools::MissionRunOptions r;
  r.mission = (data / "dock.yaml").string();
  r.world = o.world;
  r.scenario = (data / "scenarios" / "table1.yaml").string() + "#C-4";
  r.noise = o.mission_noise;
  r.out = out.string();
  r.quiet = true;
  MissionTimes t;
  const auto wall0 = std::chrono::steady_clock::now();
  const double cpu0 = process_cpu_s();
  const int code = dock6d::tools::run_robot_mission(r);
  t.cpu_s = process_cpu_s() - cpu0;
  t.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const YAML::Node summary = YAML::LoadFile((out / "summary.json").string());
  t.sim_s = summary["sim_time_s"].as<double>();
  std::error_code ec;
  fs::remove_all(out, ec);
  if (code != 0 && code != 1)
    throw std::runtime_error("the C-4 run ended in error: " +
                             summary["failure_message"].as<std::string>(""));
  return t;
}

int run_bench(const Options& o) {
  sim::WorldOptions opt;
  try {
    opt = sim::load_world_options(o.world);
  } catch (const sim::WorldFileError& e) {
    std::cerr << e.what() << "\n";
    return dock6d::cli::kExitBadInput;
  }
  std::vector<std::pair<std::string, double>> rows;
  rows.emplace_back("physics_real_time_factor", physics_rtf(opt, o.sim_seconds, false));
  {
    sim::WorldOptions q = opt;
    q.physics.stepper = "quickstep";
    rows.emplace_back("physics_real_time_factor_quickstep", physics_rtf(q, o.sim_seconds, false));
  }
  rows.emplace_back("physics_with_camera_real_time_factor",
                    physics_rtf(opt, 0.5 * o.sim_seconds, true));

  // Frames from the start pose, the rig turning slowly so the view changes.
  auto w = sim::SimWorld::create(opt);
  std::vector<sim::Scene> scenes;
  w->command_wheel_speed(opt.system_a.wheel_max_speed_rad_s);
  for (int i = 0; i < o.frames; ++i) {
    w->wait(1.0 / 15);
    scenes.push_back(w->scene());
  }
  const auto render_ms = [&](const sim::NoiseProfile& noise, std::vector<cv::Mat>* keep) {
    sim::CameraSensor sensor(opt.camera, noise, opt.target_module.tag_id, opt.seed);
    std::vector<double> ms;
    for (int i = 0; i < 5; ++i)
      (void)sensor.capture(scenes.front(), noise.exposure_gain);  // warm-up
    for (const auto& sc : scenes) {
      const double t0 = thread_cpu_s();
      cv::Mat img = sensor.capture(sc, noise.exposure_gain);
      ms.push_back((thread_cpu_s() - t0) * 1e3);
      // Kept frames are copied outside the timing: a run releases its frames,
      // so the allocator reuses their memory instead of mapping fresh pages.
      if (keep) keep->push_back(img.clone());
    }
    return median(ms);
  };
  std::vector<cv::Mat> images;
  rows.emplace_back("render_ms_per_frame", render_ms(sim::noise_profile(opt, "ideal"), &images));
  rows.emplace_back("render_ms_per_frame_hardware_like",
                    render_ms(sim::noise_profile(opt, "hardware_like"), nullptr));

  apriltag_family_t* fam = tag36h11_create();
  apriltag_detector_t* td = apriltag_detector_create();
  apriltag_detector_add_family(td, fam);
  td->quad_decimate = 1.0;
  td->nthreads = 1;
  std::vector<double> ms;
  int found = 0;
  for (const auto& img : images) {
    const double t0 = thread_cpu_s();
    cv::Mat gray;
    cv::cvtColor(img, gray, cv::COLOR_BGR2GRAY);
    image_u8_t im{gray.cols, gray.rows, static_cast<int32_t>(gray.step), gray.data};
    zarray_t* dets = apriltag_detector_detect(td, &im);
    ms.push_back((thread_cpu_s() - t0) * 1e3);
    found += zarray_size(dets) > 0 ? 1 : 0;
    apriltag_detections_destroy(dets);
  }
  apriltag_detector_destroy(td);
  tag36h11_destroy(fam);
  rows.emplace_back("detect_ms_per_frame", median(ms));
  rows.emplace_back("detect_frames_with_tag", found);
  rows.emplace_back("frames", static_cast<double>(images.size()));
  rows.emplace_back("image_width_px", opt.camera.width_px);
  rows.emplace_back("image_height_px", opt.camera.height_px);
  if (!o.skip_mission) {
    MissionTimes m;
    try {
      m = mission_times(o);
    } catch (const std::exception& e) {
      std::cerr << "dock6d bench sim: " << e.what() << "\n";
      return dock6d::cli::kExitFailure;
    }
    rows.emplace_back("mission_real_time_factor", m.sim_s / m.wall_s);
    rows.emplace_back("mission_real_time_factor_cpu", m.sim_s / m.cpu_s);
    rows.emplace_back("mission_share_of_physics_speed", m.sim_s / m.cpu_s / rows.front().second);
    rows.emplace_back("mission_sim_seconds", m.sim_s);
  }

  if (o.csv) {
    std::cout << "metric,value\n";
    for (const auto& [k, v] : rows) std::cout << k << "," << fmt::format("{:.4g}", v) << "\n";
  } else {
    std::cout << fmt::format("world: {}\n", o.world);
    for (const auto& [k, v] : rows) std::cout << fmt::format("  {:<40} {:>10.4g}\n", k, v);
  }
  return dock6d::cli::kExitSuccess;
}

const dock6d::cli::Command bench_sim_cmd{
    "bench sim",
    "Benchmark the simulated world: physics real-time factor, camera render and tag detection",
    [](CLI::App& sub) {
      auto o = std::make_shared<Options>();
      sub.add_option("--world", o->world, "World file (default: missions/worlds/default.yaml)")
          ->check(CLI::ExistingFile);
      sub.add_flag("--csv", o->csv, "Print CSV (metric,value)");
      sub.add_option("--sim-seconds", o->sim_seconds, "Simulated seconds per physics run")
          ->check(CLI::Range(0.1, 1e5));
      sub.add_option("--frames", o->frames, "Frames rendered and detected")
          ->check(CLI::Range(1, 100000));
      sub.add_flag("--skip-mission", o->skip_mission,
                   "Leave out the whole-mission rows (one C-4 run)");
      sub.add_option("--mission-noise", o->mission_noise,
                     "Noise profile of the C-4 run (default hardware_like)");
      return [o] { return run_bench(*o); };
    }};

}  // namespace
