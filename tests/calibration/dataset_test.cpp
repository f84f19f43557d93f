// Dataset folders: what DatasetWriter writes read_dataset reads back, and
// each malformed file is a DataError at file:line:column.
#include "calibration/dataset.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <ostream>
#include <string>

#include "calibration/calibration_error.hpp"
#include "calibration/synthetic_dataset.hpp"
#include "tests/support/dock6d_cli.hpp"

namespace dock6d::calibration {
namespace {

namespace fs = std::filesystem;

fs::path small_dataset(const std::string& name) {
  const fs::path dir = testing::scratch_path("calib_dataset", name);
  const HandEyeScene s = make_hand_eye_scene(1, 3);
  DatasetWriter w(dir.string(), s.camera, s.board);
  const cv::Mat img(s.camera.height_px, s.camera.width_px, CV_8UC1, cv::Scalar(128));
  for (const auto& e : s.base_T_ee) w.add_view(img, e);
  w.finish();
  return dir;
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

std::string error_of(const fs::path& dir, PoseKind kind) {
  try {
    read_dataset(dir.string(), kind);
  } catch (const DataError& e) {
    return e.what();
  }
  return "";
}

TEST(Dataset, WhatIsWrittenIsReadBack) {
  const fs::path dir = small_dataset("roundtrip");
  const HandEyeScene s = make_hand_eye_scene(1, 3);
  const Dataset d = read_dataset(dir.string(), PoseKind::kEndEffector);
  EXPECT_EQ(d.camera.width_px, 640);
  EXPECT_DOUBLE_EQ(d.camera.fx, s.camera.fx);
  ASSERT_EQ(d.board.tags.size(), s.board.tags.size());
  EXPECT_EQ(d.board.tags[5].id, s.board.tags[5].id);
  EXPECT_DOUBLE_EQ(d.board.tags[5].corners_m[2].x(), s.board.tags[5].corners_m[2].x());
  ASSERT_EQ(d.poses.size(), 3u);
  EXPECT_LT((d.poses[2].base_T_ee.matrix() - s.base_T_ee[2].matrix()).norm(), 1e-12);
  EXPECT_EQ(d.poses[0].image, "view_000.png");
  // No temporary file is left beside poses.yaml.
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

TEST(Dataset, MissingFileIsAnErrorAtTheFile) {
  const fs::path dir = small_dataset("missing");
  fs::remove(dir / "camera.yaml");
  EXPECT_NE(error_of(dir, PoseKind::kEndEffector)
                .find("camera.yaml:1:1: cannot open the file: it does not exist"),
            std::string::npos);
}

// One file of a small dataset replaced by a malformed one, and the error
// read_dataset must report (file:line:column and what is wrong).
struct BadFile {
  const char* name;
  const char* file;
  const char* text;
  PoseKind kind;
  const char* error;
};

void PrintTo(const BadFile& c, std::ostream* os) { *os << c.name; }

const BadFile kBadFiles[] = {
    {"UnknownKeyIsAnErrorAtItsLine", "camera.yaml",
     "width: 640\nheight: 480\nfx: 500\nfy: 500\ncx: 320\ncy: 240\n"
     "distortion: [0, 0, 0, 0, 0]\nfocal: 3\n",
     PoseKind::kEndEffector, "camera.yaml:8:1: unknown key 'focal' in camera.yaml"},
    {"WrongDistortionCountIsAnError", "camera.yaml",
     "width: 640\nheight: 480\nfx: 500\nfy: 500\ncx: 320\ncy: 240\ndistortion: [0, 0, 0]\n",
     PoseKind::kEndEffector,
     "camera.yaml:7:13: 'distortion' has 3 values (expected a list of 5 numbers)"},
    {"NonRigidPoseIsAnError", "poses.yaml",
     "poses:\n  - image: view_000.png\n    base_T_ee: [2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, "
     "0, 1]\n",
     PoseKind::kEndEffector, "poses.yaml:3:16: poses[0].base_T_ee is not a rigid transform"},
    {"MissingImageIsAnError", "poses.yaml",
     "poses:\n  - {image: nowhere.png, joints_rad: [0, 0]}\n", PoseKind::kJoints,
     "poses.yaml:2:13: poses[0].image 'nowhere.png' does not exist"},
    {"JointVectorsOfDifferentLengthsAreAnError", "poses.yaml",
     "poses:\n  - {image: view_000.png, joints_rad: [0, 0, 0]}\n"
     "  - {image: view_001.png, joints_rad: [0, 0]}\n",
     PoseKind::kJoints, "poses.yaml:3:39: poses[1].joints_rad has 2 angles, expected 3"},
    {"RepeatedTagIdIsAnError", "board.yaml",
     "family: tag36h11\ntags:\n"
     "  - {id: 1, corners_m: [[0, 0.05, 0], [0.05, 0.05, 0], [0.05, 0, 0], [0, 0, 0]]}\n"
     "  - {id: 1, corners_m: [[0, 0.05, 0], [0.05, 0.05, 0], [0.05, 0, 0], [0, 0, 0]]}\n",
     PoseKind::kEndEffector, "board.yaml:4:10: tag id 1 appears twice"},
};

class DatasetBadFile : public ::testing::TestWithParam<BadFile> {};

TEST_P(DatasetBadFile, IsADataErrorAtItsPlace) {
  const BadFile& c = GetParam();
  const fs::path dir = small_dataset(c.name);
  write(dir / c.file, c.text);
  const std::string e = error_of(dir, c.kind);
  EXPECT_NE(e.find(c.error), std::string::npos) << e;
}

INSTANTIATE_TEST_SUITE_P(, DatasetBadFile, ::testing::ValuesIn(kBadFiles),
                         [](const ::testing::TestParamInfo<BadFile>& i) {
                           return std::string(i.param.name);
                         });

TEST(Dataset, AtomicWriteReplacesTheWholeFile) {
  const fs::path dir = testing::scratch_path("calib_dataset", "atomic");
  fs::create_directories(dir);
  write_file_atomically((dir / "a.yaml").string(), "one: 1\n");
  write_file_atomically((dir / "a.yaml").string(), "two: 2\n");
  EXPECT_EQ(testing::read_text(dir / "a.yaml"), "two: 2\n");
  EXPECT_THROW(write_file_atomically((dir / "no" / "a.yaml").string(), "x"), std::runtime_error);
}

}  // namespace
}  // namespace dock6d::calibration
