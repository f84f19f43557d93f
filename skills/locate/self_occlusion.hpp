// Which part of the tag the arm's own links hide from its camera, predicted
// from the kinematics: the chain's collision boxes (world/model/chain.hpp)
// placed by forward kinematics at the joint readings, the camera's pinhole
// model, and a tag pose (a located one, or a guess from the marker:
// skills/locate/view_choice.hpp). Nothing is rendered and no simulator is
// asked: the same prediction runs on the hardware.
//
// A point of the tag is covered when its line of sight, from the camera
// centre (clipped at near_m in front of it, the renderer's near plane) to
// the point, passes through a link box: exactly where its pixel lies inside
// the projection of a box that is nearer than the point (checked against
// the renderer of world/sim in tests/skills/locate/self_occlusion_test.cpp).
// A margin of cover_margin_px around each box's outline counts as covered. The region that
// must be seen is the tag with its white border (the detector needs the
// quiet zone: tag36h11's printed square is 10 cells, its black square 8).
//
// Easiest path:
//   ChainKinematics kin(robot.chain());
//   TagViewPrediction p = predict_tag_view(kin, robot.chain(), q, robot.camera_intrinsics(),
//                                          tag_in_base, tag_size_m);
//   if (p.clear()) { ... the whole tag in the image and nothing of the arm in front ... }
//
// Lens distortion is ignored (the pinhole of fx, fy, cx, cy); margin_px
// covers a few pixels of it.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "world/kinematics/chain_kinematics.hpp"
#include "world/model/chain.hpp"
#include "world/robot.hpp"

namespace dock6d::skills::locate {

using Pose = Eigen::Isometry3d;

// One collision box of the arm, placed: its centre pose and full edge
// lengths in the arm-base frame, and which link of which module it is.
struct LinkBox {
  Pose center = Pose::Identity();
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();
  int module = -1;
  int link = -1;
};

// Every link box of `chain` at joints q (size kin.dof(); throws
// std::invalid_argument otherwise), modules in order, links in module
// order; links without a box (a zero edge) are left out.
std::vector<LinkBox> link_boxes(const world::kinematics::ChainKinematics& kin,
                                const world::model::Chain& chain, const Eigen::VectorXd& q);

struct TagViewOptions {
  double near_m = 0.005;       // lines of sight start this far in front of the camera
  double border_scale = 1.25;  // region to see: this times the black square (10 / 8: the border)
  int grid = 10;               // the region sampled on grid x grid points for the fractions
  double margin_px = 10;       // "in the image": this far inside its edges
  // A point also counts as covered when a link box lies within this many
  // pixels of it in the image (the joints' play and the encoders' error
  // move the links by a few pixels; 0: the exact outline).
  double cover_margin_px = 4;

  bool IsValid(std::string* error) const;
};

struct TagViewPrediction {
  // Every corner of the region at least near_m in front of the camera.
  bool in_front = false;
  // The region's corners in the image (pinhole), in the tag frame's order
  // (-x -y), (+x -y), (+x +y), (-x +y); meaningless when !in_front.
  std::array<Eigen::Vector2d, 4> corners_px;
  int corners_in_image = 0;  // inside the image by margin_px
  int corners_covered = 0;   // behind a link box
  // Of the region's grid points: behind a link box, and outside the image
  // (by margin_px) or behind the camera.
  double covered_fraction = 0;
  double outside_fraction = 0;
  // The box covering the most grid points (-1: none covers any).
  int covering_module = -1;
  int covering_link = -1;

  bool in_image() const { return in_front && corners_in_image == 4; }
  bool occluded() const { return covered_fraction > 0 || corners_covered > 0; }
  // The whole region in the image and no link in front of any of it.
  bool clear() const { return in_image() && !occluded(); }
};

// The prediction for a camera at `camera_in_base` (OpenCV frame: z along the
// optical axis) and boxes placed in the same frame. `tag_in_base`: the tag
// frame (AprilTag's: x right, y down as printed, z into the tag);
// `tag_size_m`: the black square's edge. Throws std::invalid_argument when
// the options are not valid or the intrinsics have no focal length.
TagViewPrediction predict_tag_view(const Pose& camera_in_base, const std::vector<LinkBox>& boxes,
                                   const world::CameraIntrinsics& camera, const Pose& tag_in_base,
                                   double tag_size_m, const TagViewOptions& options = {});

// The same with the camera and the boxes from forward kinematics at q.
TagViewPrediction predict_tag_view(const world::kinematics::ChainKinematics& kin,
                                   const world::model::Chain& chain, const Eigen::VectorXd& q,
                                   const world::CameraIntrinsics& camera, const Pose& tag_in_base,
                                   double tag_size_m, const TagViewOptions& options = {});

// Whether the segment from `from` to `to` (arm-base frame) passes through
// `box`, grown by margin_m on each side, at a parameter in [t_min, 1]
// (0 at `from`, 1 at `to`).
bool segment_hits_box(const Eigen::Vector3d& from, const Eigen::Vector3d& to, const LinkBox& box,
                      double margin_m, double t_min = 0);

}  // namespace dock6d::skills::locate
