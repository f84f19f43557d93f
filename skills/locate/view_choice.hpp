// Where to look from when the marker is in view and the tag is not (wholly)
// seen: camera poses that step back along the optical axis and turn about
// the marker (the arm's pitch moves the image in y, which centring, a turn
// of the rig, cannot), each solved by IK and kept only when the predicted
// view (skills/locate/self_occlusion.hpp) has every guess of the tag in the
// image and none of it behind the arm's own links; the nearest such pose in
// joint space wins. Views that already failed (the tag not seen from there)
// are excluded, so a retry after target_lost looks from somewhere else.
//
// Before the tag is seen its pose is a guess from the marker alone: the
// marker's distance from its blob's area (the marker's printed size, seen
// on a face whose normal is the rig's up), and its yaw unknown, so the tag,
// printed beside the marker, may lie anywhere on a circle about it:
// tag_guesses_from_marker() returns one tag pose every 360 / yaws degrees,
// and a view must suit all of them.
//
// Easiest path (the `locate` node):
//   auto guesses = tag_guesses_from_marker(kin.camera(q), k, blob.centroid, blob.area, sheet, up);
//   auto candidates = view_candidates(kin.camera(q), guesses_centre(guesses), {});
//   ViewChoice c = choose_view({kin, chain, q, k, tag_size_m, up}, guesses, candidates,
//                              failed_views, *tracker, {});
//   if (c.ok()) ... move to c.best().q ...  else ... fail with c.message ...
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "skills/locate/self_occlusion.hpp"
#include "skills/plan/ik_solver.hpp"

namespace dock6d::skills::locate {

// Where the target module's tag and marker are printed (its data sheet).
struct MarkerSheet {
  double marker_size_m = 0.024;                              // edge of the green square
  Eigen::Vector3d marker_in_dock = Eigen::Vector3d::Zero();  // its centre, target dock frame
  Pose dock_in_tag = Pose::Identity();                       // the target dock in the tag frame
};

// Tag poses (arm-base frame) that fit a marker blob of `area_px` pixels
// centred at `centroid_px` (undistorted pixel coordinates) seen by a camera
// at `camera_in_base`, with the target's dock normal along `up` (unit, arm
// base frame): one every 360 / yaws degrees of the target's yaw about `up`.
// Empty when the blob's ray does not meet a face turned towards the camera
// or area_px <= 0.
std::vector<Pose> tag_guesses_from_marker(const Pose& camera_in_base,
                                          const world::CameraIntrinsics& camera,
                                          const Eigen::Vector2d& centroid_px, double area_px,
                                          const MarkerSheet& sheet, const Eigen::Vector3d& up,
                                          int yaws = 12);

// The marker's centre the guesses were made from: their mean tag centre is
// not it, so tag_guesses_from_marker's first step is exposed as well.
Eigen::Vector3d marker_point_from_blob(const Pose& camera_in_base,
                                       const world::CameraIntrinsics& camera,
                                       const Eigen::Vector2d& centroid_px, double area_px,
                                       double marker_size_m, const Eigen::Vector3d& up,
                                       bool* ok = nullptr);

struct ViewCandidateOptions {
  std::vector<double> back_m{0.0, 0.04, 0.08, 0.12};  // steps back along the optical axis
  // Turns about the aim point, about the camera's x axis (the image moves
  // in y) and about its y axis, each of these values.
  std::vector<double> turn_rad{0.0, -0.2, 0.2};
};

// One candidate: the camera pose and how it was made from the camera now.
struct ViewCandidate {
  Pose camera = Pose::Identity();
  double back_m = 0;      // stepped back this far from the aim distance
  double turn_x_rad = 0;  // turned about the aim point, about the camera's x ...
  double turn_y_rad = 0;  // ... and its y
  bool aimed = false;     // the optical axis through the aim point (else the axis as it is)
  std::string describe() const;
};

// The camera as it is stepped back (aimed = false: the old `locate` step),
// and the camera turned by the least rotation to look at `aim` (arm-base
// frame), then turned about `aim` and stepped back, for every combination
// of the options. The first candidate is the camera as it is.
std::vector<ViewCandidate> view_candidates(const Pose& camera_now, const Eigen::Vector3d& aim,
                                           const ViewCandidateOptions& options = {});

struct ViewChoiceOptions {
  TagViewOptions view;                    // what "in the image" and "covered" mean
  double same_view_m = 0.015;             // a candidate this near a failed view ...
  double same_view_rad = 0.09;            // ... and turned less than this from it is that view
  double max_position_error_m = 0.003;    // IK: the camera this near the candidate ...
  double max_rotation_error_rad = 0.035;  // ... and turned at most this from it
  double clearance_m = 0.03;  // every link box this far above the marker's plane (along up)
};

// What the arm is and where it is now.
struct ArmView {
  const world::kinematics::ChainKinematics& kin;
  const world::model::Chain& chain;
  const Eigen::VectorXd& q_now;
  const world::CameraIntrinsics& camera;
  double tag_size_m;
  Eigen::Vector3d up;           // unit, arm-base frame
  Eigen::Vector3d floor_point;  // on the plane the links must stay above (the marker)
};

// One usable candidate: its joints and predicted views.
struct ChosenView {
  int index = -1;  // into the candidates
  Eigen::VectorXd q;
  Pose camera = Pose::Identity();  // at q
  double joint_distance_rad = 0;   // |q - q_now|
  TagViewPrediction worst;         // the guess with the least margin (in view, uncovered)
};

struct ViewChoice {
  std::vector<ChosenView> usable;  // nearest first in joint space
  // Why the others were not: counted per candidate, first reason only.
  int candidates = 0;
  int excluded = 0;      // the view of a failed look
  int unreachable = 0;   // IK off by more than the tolerances
  int too_low = 0;       // a link box under clearance_m above the marker's plane
  int occluded = 0;      // some guess of the tag behind the arm's links
  int out_of_image = 0;  // some guess of the tag not wholly in the image
  bool ok() const { return !usable.empty(); }
  const ChosenView& best() const { return usable.front(); }
  std::string summary() const;  // "12 candidates: 3 excluded, ..."
};

// The prediction for every guess at q, reduced to the worst: not in the
// image if any is not, covered as much as the most covered.
TagViewPrediction worst_prediction(const ArmView& arm, const Eigen::VectorXd& q,
                                   const std::vector<Pose>& tag_guesses,
                                   const TagViewOptions& options);

// Solves each candidate from q_now with `tracker` (a local IK solver) and
// keeps the ones that are not a failed view (camera poses in `failed_views`),
// that the arm reaches, that keep its links above the marker's plane and
// from which every guess is clear (predict_tag_view). Throws
// std::invalid_argument when the options are not valid.
ViewChoice choose_view(const ArmView& arm, const std::vector<Pose>& tag_guesses,
                       const std::vector<ViewCandidate>& candidates,
                       const std::vector<Pose>& failed_views, plan::IkSolver& tracker,
                       const ViewChoiceOptions& options = {});

// Whether two camera poses are the same view by the options' thresholds.
bool same_view(const Pose& a, const Pose& b, const ViewChoiceOptions& options = {});

}  // namespace dock6d::skills::locate
