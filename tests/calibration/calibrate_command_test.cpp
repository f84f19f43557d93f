// `dock6d calibrate` as a user runs it, on rendered dataset folders with
// known truth (tag board images through a distorted camera, the real
// AprilTag detector), and on bad data: each a clear error, exit 2, and no
// calibration file written.
#include "calibration/calibrate_command.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "calibration/calibration_error.hpp"
#include "calibration/calibration_file.hpp"
#include "calibration/camera_model.hpp"
#include "calibration/dataset.hpp"
#include "calibration/synthetic_dataset.hpp"
#include "tests/support/dock6d_cli.hpp"
#include "tests/support/opencv_intrinsics.hpp"
#include "world/model/chain_io.hpp"

namespace dock6d::calibration {
namespace {

// The chain files of the source tree (DOCK6D_SOURCE_DIR, absolute).
std::string data_file(const std::string& name) {
  return std::string(DOCK6D_SOURCE_DIR) + "/world/data/" + name;
}

world::model::Chain three_modules(world::model::Chain chain) {
  chain.append(world::model::load_module(data_file("superbot_module.yaml")));
  chain.name = "arm_3modules";
  return chain;
}

namespace fs = std::filesystem;
constexpr double kDeg = M_PI / 180;

// A rendered hand-eye dataset: the scene's truth, images from its camera.
struct HandEyeFolder {
  HandEyeScene scene;
  fs::path dir;
};

HandEyeFolder hand_eye_folder(const std::string& name, int views, bool distorted = true) {
  HandEyeFolder f{make_hand_eye_scene(11, views), testing::scratch_path("calib_cli", name)};
  if (distorted) f.scene.camera.distortion = {-0.09, 0.01, 0, 0, 0};
  const BoardRenderer renderer(f.scene.board, f.scene.camera);
  DatasetWriter w(f.dir.string(), f.scene.camera, f.scene.board);
  for (int i = 0; i < views; ++i)
    w.add_view(renderer.render(f.scene.camera_T_board(i), 100 + i), f.scene.base_T_ee[i]);
  w.finish();
  return f;
}

std::string cmd(const std::string& mode, const fs::path& data, const fs::path& out,
                const std::string& extra = "") {
  return "calibrate " + mode + " --data " + data.string() + " --out " + out.string() + " " + extra;
}

TEST(CalibrateCommand, HandEyeOnRenderedImages) {
  const HandEyeFolder f = hand_eye_folder("hand_eye", 20);
  const fs::path out = f.dir.parent_path() / "hand_eye_calibration.yaml";
  const fs::path log = f.dir.parent_path() / "hand_eye.log";
  ASSERT_EQ(testing::run_dock6d(cmd("hand-eye", f.dir, out), log), 0) << testing::read_text(log);
  const CalibrationFile c = read_calibration_file(out.string());
  EXPECT_EQ(c.kind, "hand-eye");
  ASSERT_TRUE(c.ee_T_camera);
  EXPECT_LT(rotation_error_rad(*c.ee_T_camera, f.scene.ee_T_camera) / kDeg, 0.05);
  EXPECT_LT(translation_error_m(*c.ee_T_camera, f.scene.ee_T_camera), 0.3e-3);
  EXPECT_LT(translation_error_m(*c.base_T_board, f.scene.base_T_board), 0.5e-3);
  EXPECT_GT(c.rms_px, 0);
  EXPECT_LT(c.rms_px, 0.3);
  EXPECT_DOUBLE_EQ(c.intrinsics.fx, f.scene.camera.fx);  // held by default
  const std::string text = testing::read_text(out);
  EXPECT_NE(text.find("held:"), std::string::npos);
  EXPECT_NE(text.find("sigma:"), std::string::npos);
}

TEST(CalibrateCommand, IntrinsicsOnRenderedImagesAgreeWithOpenCv) {
  HandEyeFolder f = hand_eye_folder("intrinsics", 20);
  // Start from a camera.yaml 2 % and 6 px off, without distortion.
  world::CameraIntrinsics start = f.scene.camera;
  start.fx *= 1.02;
  start.fy *= 0.985;
  start.cx += 6;
  start.cy -= 5;
  start.distortion = {0, 0, 0, 0, 0};
  DatasetWriter(f.dir.string() + "_tmp", start, f.scene.board);  // camera.yaml text
  fs::copy_file(f.dir.string() + "_tmp/camera.yaml", f.dir / "camera.yaml",
                fs::copy_options::overwrite_existing);
  const fs::path out = f.dir.parent_path() / "intrinsics.yaml";
  const fs::path log = f.dir.parent_path() / "intrinsics.log";
  ASSERT_EQ(testing::run_dock6d(
                "calibrate intrinsics --data " + f.dir.string() + " --out " + out.string(), log),
            0)
      << testing::read_text(log);
  const CalibrationFile c = read_calibration_file(out.string());
  const auto& t = f.scene.camera;
  EXPECT_NEAR(c.intrinsics.fx, t.fx, 0.003 * t.fx);
  EXPECT_NEAR(c.intrinsics.fy, t.fy, 0.003 * t.fy);
  EXPECT_NEAR(c.intrinsics.cx, t.cx, 1.0);
  EXPECT_NEAR(c.intrinsics.cy, t.cy, 1.0);
  EXPECT_NEAR(c.intrinsics.distortion[0], t.distortion[0], 0.01);

  // cv::calibrateCamera on the same corners.
  const Dataset d = read_dataset(f.dir.string(), PoseKind::kNone);
  const BoardObservations obs = detect_board(d);
  const testing::OpenCvIntrinsics peer = testing::opencv_intrinsics(obs, start);
  EXPECT_NEAR(c.intrinsics.fx, peer.k.at<double>(0, 0), 0.003 * t.fx);
  EXPECT_NEAR(c.intrinsics.cx, peer.k.at<double>(0, 2), 1.0);
  EXPECT_NEAR(c.intrinsics.distortion[0], peer.dist.at<double>(0), 0.01);
  EXPECT_NEAR(c.rms_px, peer.rms_px, 0.02);
}

TEST(CalibrateCommand, ChainOnRenderedImages) {
  const auto nominal = world::model::load_chain(data_file("arm_2modules.yaml"));
  const ChainTruth truth = make_chain_truth(nominal, nominal_camera(), 7);
  const Board board = make_tag_board();
  const auto q = sample_chain_views(truth, board, 25, 77);
  const fs::path dir = testing::scratch_path("calib_cli", "chain");
  const BoardRenderer renderer(board, truth.camera);
  DatasetWriter w(dir.string(), nominal_camera(), board);
  for (int i = 0; i < 25; ++i)
    w.add_view(renderer.render(truth.camera_pose(q[i]).inverse() * truth.base_T_board, 200 + i),
               q[i]);
  w.finish();
  const fs::path out = dir.parent_path() / "chain_calibration.yaml";
  const fs::path log = dir.parent_path() / "chain.log";
  const std::string chain_file = data_file("arm_2modules.yaml");
  ASSERT_EQ(testing::run_dock6d(cmd("chain", dir, out, "--chain " + chain_file), log), 0)
      << testing::read_text(log);
  EXPECT_NE(testing::read_text(log).find("held: joint_offset[0]"), std::string::npos);
  const CalibrationFile c = read_calibration_file(out.string(), &nominal);
  const ChainTruth eq = fold_held_offsets(truth, {0, 2, 3, 5});
  EXPECT_LT(std::abs(c.joint_offsets_rad[1] - eq.joint_offsets_rad[1]) / kDeg, 0.1);
  EXPECT_LT(std::abs(c.joint_offsets_rad[4] - eq.joint_offsets_rad[4]) / kDeg, 0.1);
  EXPECT_LT(rotation_error_rad(*c.ee_T_camera, eq.chain.camera_in_end_dock) / kDeg, 0.1);
  EXPECT_LT(translation_error_m(*c.ee_T_camera, eq.chain.camera_in_end_dock), 0.5e-3);
  EXPECT_LT(rotation_error_rad(c.connections[1], eq.chain.connections[1]) / kDeg, 0.2);
  EXPECT_LT(translation_error_m(c.connections[1], eq.chain.connections[1]), 0.3e-3);

  // The file is refused for another chain (three modules).
  const auto other = three_modules(nominal);
  try {
    read_calibration_file(out.string(), &other);
    FAIL() << "a calibration of another chain was accepted";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("written for chain"), std::string::npos) << e.what();
  }
  // And the dataset with a chain it was not recorded with: exit 2, nothing written.
  const fs::path other_chain = dir.parent_path() / "arm_3.yaml";
  {
    std::ofstream(other_chain)
        << "chain:\n  name: arm_3modules\n  base_mount: {xyz_m: [0, 0, -0.01]}\n  modules:\n"
           "    - {module: "
        << data_file("superbot_module.yaml")
        << "}\n    - {module: " << data_file("superbot_module.yaml")
        << "}\n    - {module: " << data_file("superbot_module.yaml")
        << "}\n  camera_in_end_dock: {xyz_m: [0.06, 0, -0.02]}\n";
  }
  const fs::path out2 = dir.parent_path() / "chain_other.yaml";
  EXPECT_EQ(testing::run_dock6d(cmd("chain", dir, out2, "--chain " + other_chain.string()), log),
            2);
  EXPECT_NE(
      testing::read_text(log).find("poses.yaml:3:5: poses[0].joints_rad has 6 angles, expected 9"),
      std::string::npos)
      << testing::read_text(log);
  EXPECT_NE(testing::read_text(log).find("recorded with another chain"), std::string::npos);
  EXPECT_FALSE(fs::exists(out2));
}

// Bad data: exit 2, the reason on stderr, no calibration file.
void expect_refused(const fs::path& data, const std::string& why,
                    const std::string& mode = "hand-eye") {
  const fs::path out = data.parent_path() / (data.filename().string() + "_out.yaml");
  const fs::path log = data.parent_path() / (data.filename().string() + ".log");
  EXPECT_EQ(testing::run_dock6d(cmd(mode, data, out), log), 2) << testing::read_text(log);
  EXPECT_NE(testing::read_text(log).find(why), std::string::npos) << testing::read_text(log);
  EXPECT_FALSE(fs::exists(out));
  for (const auto& e : fs::directory_iterator(data.parent_path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
}

TEST(CalibrateCommand, BadDataIsRefusedWithTheReason) {
  {
    const HandEyeFolder f = hand_eye_folder("no_camera", 6, false);
    fs::remove(f.dir / "camera.yaml");
    expect_refused(f.dir, "camera.yaml:1:1: cannot open the file: it does not exist");
  }
  {
    const HandEyeFolder f = hand_eye_folder("bad_image", 6, false);
    std::ofstream(f.dir / "view_003.png") << "not a png";
    expect_refused(f.dir, "poses.yaml:9:5: image 'view_003.png' cannot be read");
  }
  {
    // The images show no board (blank frames).
    const HandEyeFolder f = hand_eye_folder("no_board", 6, false);
    const cv::Mat blank(480, 640, CV_8UC1, cv::Scalar(120));
    for (int i = 0; i < 6; ++i)
      cv::imwrite((f.dir / fmt::format("view_{:03d}.png", i)).string(), blank);
    expect_refused(f.dir, "the board is not in the images");
  }
  {
    const HandEyeFolder f = hand_eye_folder("few_poses", 3, false);
    expect_refused(f.dir, "too few poses");
  }
  {
    const HandEyeFolder f = hand_eye_folder("joints_missing", 6, false);
    expect_refused(f.dir, "poses.yaml:3:5: missing key 'joints_rad' in poses[0]",
                   "chain --chain " + data_file("arm_2modules.yaml"));
  }
}

}  // namespace
}  // namespace dock6d::calibration
