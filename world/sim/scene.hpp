// What the renderer draws: a plain snapshot of the world's visible geometry
// in the table frame, taken by SimWorld at each camera exposure (cheap to
// copy; the rendering happens only when a frame is asked for).
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core/matx.hpp>
#include <vector>

namespace dock6d::world::sim {

struct SceneBox {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // box centre
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();
  cv::Vec3b color_bgr{128, 128, 128};
};

// A square drawn on a face. Frame (AprilTag's): origin at the centre, x right
// and y down as the tag is printed, z into the face.
struct SceneDecal {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  double size_m = 0;  // tag: edge of the black square; marker: edge of the square
};

// A tag of the calibration board: drawn right after the board, which is
// drawn right after the table (both lie on it).
struct SceneBoardTag {
  int id = 0;
  SceneDecal decal;  // the tag's frame and black-border edge
};

// Another target's tag and marker (a several-target world), drawn right
// after the face of box `box` as the current target's are.
struct SceneTargetDecals {
  int box = -1;
  int tag_id = 0;
  SceneDecal tag;
  SceneDecal marker;
};

struct Scene {
  double time_s = 0;
  Eigen::Vector2d table_size_m{2, 2};
  std::vector<SceneBox> boxes;
  std::vector<Eigen::Vector3d> wedge_vertices;  // 6 (prism) or none
  // The box whose face the tag and marker lie on (drawn right after that
  // face, so they are hidden exactly when it is); -1: sorted on their own.
  int decal_box = -1;
  bool has_tag = false;
  SceneDecal tag;
  SceneDecal marker;
  int tag_id = -1;  // the tag's id; -1: the renderer's own (SceneRenderer's tag_id)
  std::vector<SceneTargetDecals> more_targets;
  // The calibration board (world key calibration_board): its paper's corners
  // on the table (none: no board) and its tags.
  std::vector<Eigen::Vector3d> board_corners;
  std::vector<SceneBoardTag> board_tags;
  Eigen::Isometry3d camera_in_table = Eigen::Isometry3d::Identity();
};

}  // namespace dock6d::world::sim
