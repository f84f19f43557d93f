// The arm's own links in front of its camera: see self_occlusion.hpp.
#include "skills/locate/self_occlusion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace dock6d::skills::locate {

std::vector<LinkBox> link_boxes(const world::kinematics::ChainKinematics& kin,
                                const world::model::Chain& chain, const Eigen::VectorXd& q) {
  if (q.size() != kin.dof())
    throw std::invalid_argument("link_boxes: q has " + std::to_string(q.size()) +
                                " joints, the chain " + std::to_string(kin.dof()));
  std::vector<world::kinematics::FrameRef> refs;
  std::vector<LinkBox> out;
  for (int m = 0; m < static_cast<int>(chain.modules.size()); ++m) {
    const auto& links = chain.modules[static_cast<std::size_t>(m)].links;
    for (int l = 0; l < static_cast<int>(links.size()); ++l) {
      const auto& link = links[static_cast<std::size_t>(l)];
      if (!(link.box_size_m.array() > 0).all()) continue;
      refs.push_back(kin.link_ref(m, l));
      out.push_back({link.box_center, link.box_size_m, m, l});
    }
  }
  std::vector<Pose> frames;
  kin.frames(q, refs, frames);
  for (std::size_t i = 0; i < out.size(); ++i) out[i].center = frames[i] * out[i].center;
  return out;
}

bool segment_hits_box(const Eigen::Vector3d& from, const Eigen::Vector3d& to, const LinkBox& box,
                      double margin_m, double t_min) {
  // Slabs in the box frame: the segment's parameter interval inside each
  // pair of faces, intersected.
  const Pose inv = box.center.inverse();
  const Eigen::Vector3d a = inv * from;
  const Eigen::Vector3d d = inv.linear() * (to - from);
  const Eigen::Vector3d h = box.size_m / 2 + Eigen::Vector3d::Constant(margin_m);
  double lo = t_min, hi = 1;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-12) {
      if (std::abs(a[i]) > h[i]) return false;
      continue;
    }
    double t0 = (-h[i] - a[i]) / d[i], t1 = (h[i] - a[i]) / d[i];
    if (t0 > t1) std::swap(t0, t1);
    lo = std::max(lo, t0);
    hi = std::min(hi, t1);
    if (lo > hi) return false;
  }
  return true;
}

bool TagViewOptions::IsValid(std::string* error) const {
  const auto bad = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (!(near_m >= 0)) return bad("near_m must be >= 0");
  if (!(border_scale >= 1)) return bad("border_scale must be >= 1 (the black square at least)");
  if (grid < 2) return bad("grid must be >= 2");
  if (!(margin_px >= 0)) return bad("margin_px must be >= 0");
  if (!(cover_margin_px >= 0)) return bad("cover_margin_px must be >= 0");
  return true;
}

TagViewPrediction predict_tag_view(const Pose& camera_in_base, const std::vector<LinkBox>& boxes,
                                   const world::CameraIntrinsics& camera, const Pose& tag_in_base,
                                   double tag_size_m, const TagViewOptions& o) {
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument("predict_tag_view: " + why);
  if (!(camera.fx > 0 && camera.fy > 0))
    throw std::invalid_argument("predict_tag_view: the camera has no focal length");
  const Pose base_to_camera = camera_in_base.inverse();
  const Eigen::Vector3d eye = camera_in_base.translation();
  const double half = 0.5 * tag_size_m * o.border_scale;
  const auto in_image = [&](const Eigen::Vector3d& p_cam, Eigen::Vector2d* px) {
    if (p_cam.z() < o.near_m) return false;
    *px = {camera.fx * p_cam.x() / p_cam.z() + camera.cx,
           camera.fy * p_cam.y() / p_cam.z() + camera.cy};
    return px->x() >= o.margin_px && px->y() >= o.margin_px &&
           px->x() <= camera.width_px - 1 - o.margin_px &&
           px->y() <= camera.height_px - 1 - o.margin_px;
  };
  // Which box (index) hides a point of the tag, -1 for none: the line of
  // sight to it, and with a margin the lines to the points cover_margin_px
  // beside it in the image (at its depth).
  const auto covering = [&](const Eigen::Vector3d& p_base) {
    const Eigen::Vector3d p_cam = base_to_camera * p_base;
    const double dx = o.cover_margin_px * std::max(p_cam.z(), 0.0) / camera.fx;
    const double dy = o.cover_margin_px * std::max(p_cam.z(), 0.0) / camera.fy;
    const int rays = o.cover_margin_px > 0 ? 5 : 1;
    const std::array<Eigen::Vector3d, 5> offsets{
        Eigen::Vector3d::Zero(), Eigen::Vector3d(dx, 0, 0), Eigen::Vector3d(-dx, 0, 0),
        Eigen::Vector3d(0, dy, 0), Eigen::Vector3d(0, -dy, 0)};
    for (int r = 0; r < rays; ++r) {
      const Eigen::Vector3d to = camera_in_base * (p_cam + offsets[static_cast<std::size_t>(r)]);
      const double length = (to - eye).norm();
      const double t_min = length > 0 ? o.near_m / length : 0;
      for (std::size_t b = 0; b < boxes.size(); ++b)
        if (segment_hits_box(eye, to, boxes[b], 0, t_min)) return static_cast<int>(b);
    }
    return -1;
  };

  TagViewPrediction p;
  p.in_front = true;
  const std::array<Eigen::Vector2d, 4> signs{Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, -1),
                                             Eigen::Vector2d(1, 1), Eigen::Vector2d(-1, 1)};
  for (int c = 0; c < 4; ++c) {
    const Eigen::Vector3d corner =
        tag_in_base * Eigen::Vector3d(half * signs[c].x(), half * signs[c].y(), 0);
    const Eigen::Vector3d p_cam = base_to_camera * corner;
    if (p_cam.z() < o.near_m) p.in_front = false;
    if (in_image(p_cam, &p.corners_px[c])) ++p.corners_in_image;
    if (covering(corner) >= 0) ++p.corners_covered;
  }
  std::vector<int> hits(boxes.size(), 0);
  int covered = 0, outside = 0;
  for (int i = 0; i < o.grid; ++i) {
    for (int j = 0; j < o.grid; ++j) {
      // Cell centres of a grid x grid partition of the region.
      const double x = half * (2.0 * (i + 0.5) / o.grid - 1);
      const double y = half * (2.0 * (j + 0.5) / o.grid - 1);
      const Eigen::Vector3d point = tag_in_base * Eigen::Vector3d(x, y, 0);
      Eigen::Vector2d px;
      if (!in_image(base_to_camera * point, &px)) ++outside;
      const int b = covering(point);
      if (b >= 0) {
        ++covered;
        ++hits[static_cast<std::size_t>(b)];
      }
    }
  }
  const double n = static_cast<double>(o.grid * o.grid);
  p.covered_fraction = covered / n;
  p.outside_fraction = outside / n;
  const auto most = std::max_element(hits.begin(), hits.end());
  if (most != hits.end() && *most > 0) {
    const LinkBox& b = boxes[static_cast<std::size_t>(most - hits.begin())];
    p.covering_module = b.module;
    p.covering_link = b.link;
  }
  return p;
}

TagViewPrediction predict_tag_view(const world::kinematics::ChainKinematics& kin,
                                   const world::model::Chain& chain, const Eigen::VectorXd& q,
                                   const world::CameraIntrinsics& camera, const Pose& tag_in_base,
                                   double tag_size_m, const TagViewOptions& options) {
  return predict_tag_view(kin.camera(q), link_boxes(kin, chain, q), camera, tag_in_base, tag_size_m,
                          options);
}

}  // namespace dock6d::skills::locate
