// Choosing a view of the tag clear of the arm's own links: see view_choice.hpp.
#include "skills/locate/view_choice.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace dock6d::skills::locate {
namespace {

double rotation_angle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

// A unit vector perpendicular to `up`, as close to `hint` as may be.
Eigen::Vector3d perpendicular(const Eigen::Vector3d& up, const Eigen::Vector3d& hint) {
  Eigen::Vector3d x = hint - up * up.dot(hint);
  if (x.norm() < 1e-6) x = up.unitOrthogonal();
  return x.normalized();
}

}  // namespace

Eigen::Vector3d marker_point_from_blob(const Pose& camera_in_base,
                                       const world::CameraIntrinsics& camera,
                                       const Eigen::Vector2d& centroid_px, double area_px,
                                       double marker_size_m, const Eigen::Vector3d& up, bool* ok) {
  if (ok) *ok = false;
  if (!(area_px > 0) || !(marker_size_m > 0) || !(camera.fx > 0 && camera.fy > 0))
    return Eigen::Vector3d::Zero();
  const Eigen::Vector3d ray_cam = Eigen::Vector3d((centroid_px.x() - camera.cx) / camera.fx,
                                                  (centroid_px.y() - camera.cy) / camera.fy, 1)
                                      .normalized();
  const Eigen::Vector3d ray = camera_in_base.linear() * ray_cam;
  // The face must be turned towards the camera (its normal against the ray).
  const double facing = -up.normalized().dot(ray);
  if (facing < 0.1) return Eigen::Vector3d::Zero();
  // A small patch of area A at distance s along a ray at angle alpha off the
  // optical axis, its normal at cos = facing to the ray, covers
  // fx fy A facing / (s^2 cos^3 alpha) pixels.
  const double cos_alpha = ray_cam.z();
  const double s = std::sqrt(camera.fx * camera.fy * marker_size_m * marker_size_m * facing /
                             (area_px * cos_alpha * cos_alpha * cos_alpha));
  if (ok) *ok = true;
  return camera_in_base.translation() + s * ray;
}

std::vector<Pose> tag_guesses_from_marker(const Pose& camera_in_base,
                                          const world::CameraIntrinsics& camera,
                                          const Eigen::Vector2d& centroid_px, double area_px,
                                          const MarkerSheet& sheet, const Eigen::Vector3d& up_in,
                                          int yaws) {
  bool ok = false;
  const Eigen::Vector3d up = up_in.normalized();
  const Eigen::Vector3d marker = marker_point_from_blob(camera_in_base, camera, centroid_px,
                                                        area_px, sheet.marker_size_m, up, &ok);
  std::vector<Pose> out;
  if (!ok || yaws < 1) return out;
  const Eigen::Vector3d x0 = perpendicular(up, camera_in_base.linear().col(0));
  Eigen::Matrix3d level;
  level << x0, up.cross(x0), up;
  const Pose tag_in_dock = sheet.dock_in_tag.inverse();
  for (int k = 0; k < yaws; ++k) {
    Pose dock = Pose::Identity();
    dock.linear() = level * Eigen::AngleAxisd(2 * M_PI * k / yaws, Eigen::Vector3d::UnitZ());
    dock.translation() = marker - dock.linear() * sheet.marker_in_dock;
    out.push_back(dock * tag_in_dock);
  }
  return out;
}

std::string ViewCandidate::describe() const {
  if (!aimed)
    return back_m == 0 ? "the view as it is"
                       : fmt::format("{:.0f} mm back along the optical axis", back_m * 1000);
  return fmt::format(
      "aimed at the marker, turned {:.0f} / {:.0f} deg about the camera's x / y, "
      "{:.0f} mm back",
      turn_x_rad * 180 / M_PI, turn_y_rad * 180 / M_PI, back_m * 1000);
}

std::vector<ViewCandidate> view_candidates(const Pose& camera_now, const Eigen::Vector3d& aim,
                                           const ViewCandidateOptions& o) {
  std::vector<ViewCandidate> out;
  for (double d : o.back_m)
    out.push_back({camera_now * Eigen::Translation3d(0, 0, -d), d, 0, 0, false});
  const Eigen::Vector3d eye = camera_now.translation();
  const Eigen::Vector3d to_aim = aim - eye;
  if (to_aim.norm() < 1e-6) return out;
  Pose aimed = camera_now;
  aimed.linear() =
      Eigen::Quaterniond::FromTwoVectors(camera_now.linear().col(2), to_aim.normalized())
          .toRotationMatrix() *
      camera_now.linear();
  for (double tx : o.turn_rad) {
    for (double ty : o.turn_rad) {
      // Turned about the aim point: the aim stays on the optical axis.
      const Eigen::Matrix3d turn = Eigen::AngleAxisd(tx, aimed.linear().col(0)).toRotationMatrix() *
                                   Eigen::AngleAxisd(ty, aimed.linear().col(1)).toRotationMatrix();
      Pose turned = Pose::Identity();
      turned.linear() = turn * aimed.linear();
      turned.translation() = aim + turn * (eye - aim);
      for (double d : o.back_m)
        out.push_back({turned * Eigen::Translation3d(0, 0, -d), d, tx, ty, true});
    }
  }
  return out;
}

bool same_view(const Pose& a, const Pose& b, const ViewChoiceOptions& o) {
  return (a.translation() - b.translation()).norm() <= o.same_view_m &&
         rotation_angle(a.linear(), b.linear()) <= o.same_view_rad;
}

TagViewPrediction worst_prediction(const ArmView& arm, const Eigen::VectorXd& q,
                                   const std::vector<Pose>& tag_guesses,
                                   const TagViewOptions& options) {
  const Pose camera = arm.kin.camera(q);
  const std::vector<LinkBox> boxes = link_boxes(arm.kin, arm.chain, q);
  TagViewPrediction worst;
  bool first = true;
  for (const Pose& tag : tag_guesses) {
    const TagViewPrediction p =
        predict_tag_view(camera, boxes, arm.camera, tag, arm.tag_size_m, options);
    if (first) {
      worst = p;
      first = false;
      continue;
    }
    worst.in_front = worst.in_front && p.in_front;
    if (p.corners_in_image < worst.corners_in_image) {
      worst.corners_in_image = p.corners_in_image;
      worst.corners_px = p.corners_px;
    }
    worst.corners_covered = std::max(worst.corners_covered, p.corners_covered);
    worst.outside_fraction = std::max(worst.outside_fraction, p.outside_fraction);
    if (p.covered_fraction > worst.covered_fraction) {
      worst.covered_fraction = p.covered_fraction;
      worst.covering_module = p.covering_module;
      worst.covering_link = p.covering_link;
    }
  }
  return worst;
}

std::string ViewChoice::summary() const {
  return fmt::format(
      "{} candidate views: {} usable, {} where the tag was not seen before, {} out of reach, "
      "{} with a link near the target, {} with the tag (as guessed) behind the arm's links, "
      "{} with it not wholly in the image",
      candidates, usable.size(), excluded, unreachable, too_low, occluded, out_of_image);
}

ViewChoice choose_view(const ArmView& arm, const std::vector<Pose>& tag_guesses,
                       const std::vector<ViewCandidate>& candidates,
                       const std::vector<Pose>& failed_views, plan::IkSolver& tracker,
                       const ViewChoiceOptions& o) {
  std::string why;
  if (!o.view.IsValid(&why)) throw std::invalid_argument("choose_view: " + why);
  if (arm.q_now.size() != arm.kin.dof())
    throw std::invalid_argument("choose_view: q_now has " + std::to_string(arm.q_now.size()) +
                                " joints, the chain " + std::to_string(arm.kin.dof()));
  ViewChoice c;
  c.candidates = static_cast<int>(candidates.size());
  const Pose camera_in_dock = arm.chain.camera_in_end_dock;
  const Eigen::Vector3d up = arm.up.normalized();
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const ViewCandidate& v = candidates[i];
    if (std::any_of(failed_views.begin(), failed_views.end(),
                    [&](const Pose& f) { return same_view(v.camera, f, o); })) {
      ++c.excluded;
      continue;
    }
    const plan::IkResult r = tracker.solve(v.camera * camera_in_dock.inverse(), arm.q_now);
    const Pose camera = arm.kin.camera(r.q);
    if ((camera.translation() - v.camera.translation()).norm() > o.max_position_error_m ||
        rotation_angle(camera.linear(), v.camera.linear()) > o.max_rotation_error_rad) {
      ++c.unreachable;
      continue;
    }
    double lowest = std::numeric_limits<double>::infinity();
    for (const LinkBox& b : link_boxes(arm.kin, arm.chain, r.q)) {
      const double reach = (b.center.linear().transpose() * up).cwiseAbs().dot(b.size_m / 2);
      lowest = std::min(lowest, up.dot(b.center.translation() - arm.floor_point) - reach);
    }
    if (lowest < o.clearance_m) {
      ++c.too_low;
      continue;
    }
    const TagViewPrediction worst = worst_prediction(arm, r.q, tag_guesses, o.view);
    if (!tag_guesses.empty() && worst.occluded()) {
      ++c.occluded;
      continue;
    }
    if (tag_guesses.empty() || !worst.in_image()) {
      ++c.out_of_image;
      continue;
    }
    c.usable.push_back({static_cast<int>(i), r.q, camera, (r.q - arm.q_now).norm(), worst});
  }
  std::stable_sort(c.usable.begin(), c.usable.end(), [](const ChosenView& a, const ChosenView& b) {
    return a.joint_distance_rad < b.joint_distance_rad;
  });
  return c;
}

}  // namespace dock6d::skills::locate
