// A calibration dataset on disk and in memory (format: calibration/README.md).
//
// A dataset folder holds camera.yaml (nominal intrinsics), board.yaml (the
// tag board: each tag's four corners in the board frame, in the order the
// AprilTag detector reports them), poses.yaml (one entry an image: the
// image file and either the reported end-effector pose or the joint
// angles) and the images beside them.
//
// Easiest path:
//   Dataset d = read_dataset(dir, PoseKind::kEndEffector);   // throws DataError
//   DatasetWriter w(dir, camera, board);                      // recording
//   w.add_view(image, base_T_ee);  ...  w.finish();
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "world/robot.hpp"

namespace dock6d::calibration {

using Pose = Eigen::Isometry3d;

// One tag of the board: its id and its black-border corners in the board
// frame (metres), in the detector's order (skills/vision/tag_detector.hpp:
// tag-frame (-s,+s), (+s,+s), (+s,-s), (-s,-s)).
struct BoardTag {
  int id = 0;
  std::array<Eigen::Vector3d, 4> corners_m;
};

struct Board {
  std::string family = "tag36h11";
  std::vector<BoardTag> tags;
  const BoardTag* find(int id) const;
  // The edge of the first tag's black border (what the detector calls its size).
  double tag_size_m() const;
};

enum class PoseKind {
  kEndEffector,  // poses.yaml gives base_T_ee for each image (hand-eye)
  kJoints,       // poses.yaml gives joints_rad for each image (chain)
  kNone,         // neither is read (intrinsics); both are allowed
};

struct PoseRecord {
  std::string image;       // file name as written in poses.yaml
  std::string image_path;  // resolved against the dataset folder
  Pose base_T_ee = Pose::Identity();
  Eigen::VectorXd joints_rad;  // empty unless PoseKind::kJoints
  std::string where;           // "poses.yaml:line:column: " of the entry (for errors)
};

// The arm's base turns about a fixed axis between views, and nothing senses
// by how much (the rig on its pivot: the arm's own moves turn it). Its data
// sheet gives the axis, in the arm-base frame (rig.yaml of a dataset).
struct BasePivot {
  Eigen::Vector3d point_m = Eigen::Vector3d::Zero();  // a point on the axis
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();    // unit
};

// The joints have gear play, and the encoders sit on the motor side of it
// (gear_play.yaml of a dataset): at rest a joint's link lies on the side of
// the play its gravity load pushes it to, or, when the load is below
// unloaded_torque_nm, on the side the joint was approached from.
struct GearPlay {
  Eigen::Vector3d gravity_m_s2{0, 0, -9.81};  // in the arm-base frame
  double unloaded_torque_nm = 0.03;           // below this the load does not move the link
  int approach_side = -1;  // -1: every pose reached from below (the link trails: link = motor -
                           // play), +1: from above
  // Every joint reached moving against its gravity load (lifting it): the
  // motor pushes the link up onto the flank the load then rests it on, so
  // the side is the load's whatever its size (a load near the bearing
  // friction, which the fixed approach leaves anywhere in the play, and
  // a load too small to move the link alike); approach_side only where
  // the load is exactly 0.
  bool approach_against_load = false;
};

struct Dataset {
  std::string dir;
  std::optional<BasePivot> base_pivot;  // rig.yaml, when the folder has one
  std::optional<GearPlay> gear_play;    // gear_play.yaml, when the folder has one
  world::CameraIntrinsics camera;       // nominal: the starting point of a solve
  Board board;
  std::vector<PoseRecord> poses;
};

// Reads camera.yaml, board.yaml and poses.yaml from `dir`. Images are not
// read here (see board_detection.hpp), but each must exist. Throws
// DataError (file:line:column) on any problem, including joint vectors of
// different lengths and a board with repeated tag ids.
Dataset read_dataset(const std::string& dir, PoseKind kind);

// The parts alone (each is one file).
world::CameraIntrinsics read_camera_file(const std::string& path);
BasePivot read_rig_file(const std::string& path);
GearPlay read_gear_play_file(const std::string& path);
Board read_board_file(const std::string& path);

// 4x4 row-major <-> pose. from_row_major fails (returns nullopt) when the
// last row is not 0 0 0 1 or the rotation is not orthonormal within `tol`.
std::array<double, 16> to_row_major(const Pose& pose);
std::optional<Pose> from_row_major(const std::vector<double>& m, double tol = 1e-6);

// Writes a dataset folder (creates it): camera.yaml and board.yaml at
// construction, one PNG per add_view(), poses.yaml at finish(). Used by the
// tests and by missions that record calibration data. Throws
// std::runtime_error when a file cannot be written.
class DatasetWriter {
 public:
  DatasetWriter(std::string dir, const world::CameraIntrinsics& camera, const Board& board);
  // Saves `image` as view_NNN.png with the reported end-effector pose.
  void add_view(const cv::Mat& image, const Pose& base_T_ee);
  // ... or with the reported joint angles.
  void add_view(const cv::Mat& image, const Eigen::VectorXd& joints_rad);
  // Writes rig.yaml: the base turned about `pivot` between the views.
  void set_base_pivot(const BasePivot& pivot);
  // Writes gear_play.yaml.
  void set_gear_play(const GearPlay& play);
  void finish();
  int views() const { return static_cast<int>(entries_.size()); }

 private:
  std::string save_image(const cv::Mat& image);
  std::string dir_;
  std::vector<std::string> entries_;  // YAML text of each pose entry
};

// Writes `text` to `path` atomically (a temporary file beside it, then a
// rename): a reader sees the old file or the whole new one, never a part.
// Throws std::runtime_error when it cannot.
void write_file_atomically(const std::string& path, const std::string& text);

// YAML flow text of numbers with full precision: "[1, 0.5, ...]".
std::string yaml_numbers(const double* v, int n);

}  // namespace dock6d::calibration
