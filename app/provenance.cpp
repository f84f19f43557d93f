// Build and run provenance; see provenance.hpp. CMakeLists.txt defines the
// DOCK6D_* macros for this file only.
#include "app/provenance.hpp"

#include <fmt/format.h>

#include <cstdint>
#include <filesystem>

#include "executive/trace.hpp"

#ifndef DOCK6D_VERSION
#define DOCK6D_VERSION "unknown"
#endif
#ifndef DOCK6D_GIT_COMMIT
#define DOCK6D_GIT_COMMIT "unknown"
#endif
#ifndef DOCK6D_BUILD_TYPE
#define DOCK6D_BUILD_TYPE "unknown"
#endif
#ifndef DOCK6D_SOURCE_DATA_DIR
#define DOCK6D_SOURCE_DATA_DIR "missions"
#endif

namespace dock6d::tools {

namespace fs = std::filesystem;

const BuildInfo& build_info() {
  static const BuildInfo info{DOCK6D_VERSION, DOCK6D_GIT_COMMIT,
                              *DOCK6D_BUILD_TYPE ? DOCK6D_BUILD_TYPE : "unknown"};
  return info;
}

std::string version_line() {
  const BuildInfo& b = build_info();
  return fmt::format("dock6d {} (commit {}, {})", b.version, b.git_commit, b.build_type);
}

void stamp_build(RunSummary& summary) {
  const BuildInfo& b = build_info();
  summary.dock6d_version = b.version;
  summary.git_commit = b.git_commit;
  summary.build_type = b.build_type;
}

std::string data_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "dock6d" / "missions";
    if (fs::is_directory(installed, ec)) return installed.string();
  }
  return DOCK6D_SOURCE_DATA_DIR;
}

std::string tree_hash(const exec::Node& root) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const unsigned char c : exec::render_ascii(root)) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return fmt::format("{:016x}", h);
}

std::vector<std::pair<std::string, double>> noise_terms(const world::sim::NoiseProfile& n) {
  return {{"encoder_noise_deg", n.encoder_noise_deg},
          {"encoder_resolution_deg", n.encoder_resolution_deg},
          {"backlash_deg", n.backlash_deg},
          {"wheel_speed_noise_rad_s", n.wheel_speed_noise_rad_s},
          {"friction_variation", n.friction_variation},
          {"friction_ripple_nm", n.friction_ripple_nm},
          {"table_tilt_deg", n.table_tilt_deg},
          {"pixel_noise_sigma", n.pixel_noise_sigma},
          {"blur_sigma_px", n.blur_sigma_px},
          {"exposure_gain", n.exposure_gain},
          {"exposure_jitter", n.exposure_jitter},
          {"camera_latency_s", n.camera_latency_s},
          {"frame_drop_probability", n.frame_drop_probability},
          {"intrinsics_error", n.intrinsics_error},
          {"target_placement_sigma_m", n.target_placement_sigma_m}};
}

}  // namespace dock6d::tools
