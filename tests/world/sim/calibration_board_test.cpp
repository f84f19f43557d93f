// The calibration board of the world (world key calibration_board): the sim
// camera draws its tags where the world puts it, the world file that has it
// is the default world otherwise, and a bad board is a file:line:column error.
#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>

#include "skills/vision/tag_detector.hpp"
#include "world/sim/sim_world.hpp"

namespace dock6d::world::sim {
namespace {

const std::string kSrc = DOCK6D_SOURCE_DIR;

// A world file's text without its leading comment lines and without the
// calibration_board section.
std::string body_without_board(const std::string& path) {
  std::ifstream in(path);
  std::string out, line;
  bool header = true, board = false;
  while (std::getline(in, line)) {
    if (header && line.rfind('#', 0) == 0) continue;
    header = false;
    if (line.rfind("calibration_board:", 0) == 0) {
      board = true;
      continue;
    }
    if (board && (line.empty() || line[0] == ' ')) continue;
    board = false;
    out += line + "\n";
  }
  return out;
}

TEST(CalibrationBoard, TheCalibrationWorldIsTheDefaultWorldWithABoard) {
  const std::string cal = kSrc + "/missions/worlds/calibration_board.yaml";
  EXPECT_EQ(body_without_board(cal) + "\n",
            body_without_board(kSrc + "/missions/worlds/default.yaml") + "\n")
      << "keep missions/worlds/calibration_board.yaml in step with default.yaml";
  const WorldOptions w = load_world_options(cal);
  ASSERT_TRUE(w.calibration_board.has_value());
  EXPECT_EQ(board_tag_ids(w).size(), 24u);
  EXPECT_FALSE(load_world_options(default_world_path()).calibration_board.has_value());
}

std::set<int> tags_seen(const WorldOptions& w) {
  auto world = SimWorld::create(w);
  world->wait(0.5);
  const auto frame = world->camera_frame();
  EXPECT_TRUE(frame.has_value());
  skills::vision::TagDetectorOptions o;
  o.refine_photometric = false;
  skills::vision::TagDetector detector(o, world->camera_intrinsics());
  std::set<int> ids;
  for (const auto& t : detector.detect_all(frame->image)) ids.insert(t.id);
  return ids;
}

TEST(CalibrationBoard, TheCameraSeesItsTagsAtTheStartPose) {
  WorldOptions w = load_world_options(kSrc + "/missions/worlds/calibration_board.yaml");
  w.target.position_m = {0.5, 0.45, 0};  // out of view, as in missions/scenarios/calibration.yaml
  const std::set<int> ids = tags_seen(w);
  int board = 0;
  for (int id : ids) board += id >= 10 && id <= 33;
  EXPECT_GE(board, 12) << "board tags seen: "
                       << board;  // 16 of 24: the board is wider than the view
  for (int id : ids) EXPECT_TRUE(id >= 10 && id <= 33) << "not a board tag: " << id;
  // Moved off under the camera, none of them.
  w.calibration_board->position_m = {-0.5, 0.0};
  EXPECT_TRUE(tags_seen(w).empty());
}

TEST(CalibrationBoard, IdsPastTheFamilyAreAFileError) {
  const std::string path = ::testing::TempDir() + "/board_world.yaml";
  std::ofstream(path) << "calibration_board:\n  columns: 6\n  rows: 4\n  first_id: 580\n";
  try {
    load_world_options(path);
    FAIL() << "first_id 580 with 24 tags accepted";
  } catch (const WorldFileError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ":4:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("586"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace dock6d::world::sim
