// Polygon renderer and camera sensor model (see camera_renderer.hpp).
#include "world/sim/camera_renderer.hpp"

extern "C" {
#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
}

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace dock6d::world::sim {
namespace {

const cv::Scalar kBackground(60, 60, 66);
const cv::Vec3b kTableColor(150, 172, 190);
const cv::Vec3b kWedgeColor(90, 130, 170);
const cv::Scalar kMarkerColor(20, 255, 57);  // neon green, BGR
const Eigen::Vector3d kLight = Eigen::Vector3d(0.3, 0.2, 1.0).normalized();

struct Poly {
  std::array<Eigen::Vector3d, 6> p{};  // camera frame
  int n = 0;
  cv::Scalar color;
  double depth = 0;
  // -1 plain, 0 tag, 1 marker, 2 + i board tag i; another target i's
  // (Scene::more_targets) marker -2 - 2i, tag -3 - 2i.
  int decal = -1;
};

cv::Scalar shade(const cv::Vec3b& c, const Eigen::Vector3d& normal_table) {
  const double s = 0.45 + 0.55 * std::max(0.0, normal_table.dot(kLight));
  return cv::Scalar(c[0] * s, c[1] * s, c[2] * s);
}

// Sutherland-Hodgman against z >= near. Returns the clipped polygon size.
int clip_near(const Eigen::Vector3d* in, int n, double near, Eigen::Vector3d* out) {
  int m = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d& a = in[i];
    const Eigen::Vector3d& b = in[(i + 1) % n];
    const bool ain = a.z() >= near, bin = b.z() >= near;
    if (ain) out[m++] = a;
    if (ain != bin) {
      const double t = (near - a.z()) / (b.z() - a.z());
      out[m++] = a + t * (b - a);
    }
  }
  return m;
}

constexpr int kShift = 4;  // sub-pixel bits for fillConvexPoly
constexpr double kScale = 1 << kShift;

cv::Point project_fixed(const Eigen::Vector3d& p, const PinholeModel& k) {
  const double u = k.fx * p.x() / p.z() + k.cx;
  const double v = k.fy * p.y() / p.z() + k.cy;
  const double lim = 1e6;
  return cv::Point(static_cast<int>(std::lround(std::clamp(u, -lim, lim) * kScale)),
                   static_cast<int>(std::lround(std::clamp(v, -lim, lim) * kScale)));
}

void add_face(std::vector<Poly>& polys, const Eigen::Isometry3d& cam_from_table,
              const Eigen::Vector3d& cam_pos_table, const Eigen::Vector3d* pts_table, int n,
              const Eigen::Vector3d& normal_table, const cv::Scalar& color, int decal = -1,
              double depth_bias = 0) {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) centre += pts_table[i];
  centre /= n;
  if (normal_table.dot(cam_pos_table - centre) <= 0) return;  // back face
  Poly poly;
  for (auto& q : poly.p) q.setZero();
  poly.n = n;
  double depth = 0;
  for (int i = 0; i < n; ++i) {
    poly.p[i] = cam_from_table * pts_table[i];
    depth += poly.p[i].z();
  }
  poly.depth = depth / n - depth_bias;
  poly.color = color;
  poly.decal = decal;
  polys.push_back(poly);
}

// img (CV_8UC3) += the noise bank's window at (x0, y0), saturated to
// 0..255: what cv::add(img, bank(window), img, noArray(), CV_8U) computes
// (it widens both to int, adds and saturates), without its conversions to
// and from 32-bit buffers. Eight values at a time: a saturating 16-bit add
// then a saturating pack gives the same clamp (the bank's values are a few
// grey levels). The bank is CV_8SC3 when its values fit (half the memory
// read a frame) or CV_16SC3.
template <class Noise>
void add_saturated(cv::Mat& img, const cv::Mat& bank, int x0, int y0) {
  const int n = img.cols * img.channels();
  for (int y = 0; y < img.rows; ++y) {
    std::uint8_t* p = img.ptr<std::uint8_t>(y);
    const Noise* q = bank.ptr<Noise>(y0 + y) + x0 * bank.channels();
    int i = 0;
#if CV_SIMD128
    for (; i + 8 <= n; i += 8) {
      const cv::v_int16x8 a = cv::v_reinterpret_as_s16(cv::v_load_expand(p + i));
      cv::v_int16x8 b;
      if constexpr (sizeof(Noise) == 1) {
        b = cv::v_load_expand(q + i);
      } else {
        b = cv::v_load(q + i);
      }
      cv::v_pack_u_store(p + i, a + b);
    }
#endif
    for (; i < n; ++i) p[i] = static_cast<std::uint8_t>(std::clamp(int{p[i]} + int{q[i]}, 0, 255));
  }
}

// The tag's texture (BGR, one pixel a cell, white border included) at
// `largest` pixels a cell down to 1, largest first. Each level from the
// sharp cells by area averaging so edges stay where they are.
std::vector<cv::Mat> tag_mip_levels(apriltag_family_t* fam, int tag_id, int largest, int* cells) {
  image_u8_t* im = apriltag_to_image(fam, static_cast<std::uint32_t>(tag_id));
  *cells = im->width;
  cv::Mat gray(im->height, im->width, CV_8UC1);
  for (int r = 0; r < im->height; ++r)
    for (int c = 0; c < im->width; ++c) gray.at<std::uint8_t>(r, c) = im->buf[r * im->stride + c];
  // image_u8_destroy lives in libapriltag-utils, which pkg-config's apriltag
  // does not link; the image is two plain allocations.
  std::free(im->buf);
  std::free(im);
  cv::Mat bgr;
  cv::cvtColor(gray, bgr, cv::COLOR_GRAY2BGR);
  cv::Mat big;
  const int n = *cells;
  cv::resize(bgr, big, cv::Size(n * largest, n * largest), 0, 0, cv::INTER_NEAREST);
  std::vector<cv::Mat> mips;
  for (int s = largest; s >= 1; s /= 2) {
    cv::Mat level;
    if (s == largest) {
      level = big;
    } else {
      cv::resize(big, level, cv::Size(n * s, n * s), 0, 0, cv::INTER_AREA);
    }
    mips.push_back(level);
  }
  return mips;
}

// Warps a tag texture (the mip level nearest its size) onto its projected
// square `poly` (camera frame, in front of the camera).
void draw_tag(const Poly& poly, const std::vector<cv::Mat>& mips, const PinholeModel& k,
              cv::Mat& image) {
  const cv::Rect frame(0, 0, image.cols, image.rows);
  std::vector<cv::Point2f> dst(4);
  float minx = 1e9f, miny = 1e9f, maxx = -1e9f, maxy = -1e9f;
  for (int i = 0; i < 4; ++i) {
    dst[i] = cv::Point2f(static_cast<float>(k.fx * poly.p[i].x() / poly.p[i].z() + k.cx),
                         static_cast<float>(k.fy * poly.p[i].y() / poly.p[i].z() + k.cy));
    minx = std::min(minx, dst[i].x);
    maxx = std::max(maxx, dst[i].x);
    miny = std::min(miny, dst[i].y);
    maxy = std::max(maxy, dst[i].y);
  }
  const cv::Rect roi =
      cv::Rect(static_cast<int>(std::floor(minx)) - 1, static_cast<int>(std::floor(miny)) - 1,
               static_cast<int>(std::ceil(maxx - minx)) + 3,
               static_cast<int>(std::ceil(maxy - miny)) + 3) &
      frame;
  if (roi.area() <= 0) return;
  const double edge_px = std::max(maxx - minx, maxy - miny);
  std::size_t level = 0;
  while (level + 1 < mips.size() && mips[level + 1].cols >= edge_px) ++level;
  const cv::Mat& tex = mips[level];
  const float n = static_cast<float>(tex.cols);
  // Texture pixel centres are integers: its edges are at -0.5 and n-0.5.
  const std::vector<cv::Point2f> src = {
      {-0.5f, -0.5f}, {n - 0.5f, -0.5f}, {n - 0.5f, n - 0.5f}, {-0.5f, n - 0.5f}};
  for (auto& d : dst) d -= cv::Point2f(static_cast<float>(roi.x), static_cast<float>(roi.y));
  const cv::Mat h = cv::getPerspectiveTransform(src, dst);
  cv::Mat target = image(roi);
  cv::warpPerspective(tex, target, h, roi.size(), cv::INTER_LINEAR, cv::BORDER_TRANSPARENT);
}

}  // namespace

SceneRenderer::SceneRenderer(int tag_id, const std::vector<int>& board_tag_ids,
                             const std::vector<int>& more_target_tag_ids)
    : tag_id_(tag_id) {
  apriltag_family_t* fam = tag36h11_create();
  const auto in_family = [fam](int id) {
    return id >= 0 && static_cast<std::uint32_t>(id) < fam->ncodes;
  };
  bool ok = in_family(tag_id);
  for (int id : board_tag_ids) ok = ok && in_family(id);
  for (int id : more_target_tag_ids) ok = ok && in_family(id);
  if (!ok) {
    tag36h11_destroy(fam);
    throw std::invalid_argument("tag id out of range for tag36h11");
  }
  // Mips: 10*2^7 = 1280 px down to 10 px.
  tag_mips_ = tag_mip_levels(fam, tag_id, 128, &cells_);
  int cells = cells_;
  for (int id : board_tag_ids) board_mips_.emplace_back(id, tag_mip_levels(fam, id, 32, &cells));
  for (int id : more_target_tag_ids)
    target_mips_.emplace_back(id, tag_mip_levels(fam, id, 128, &cells));
  tag36h11_destroy(fam);
}

void SceneRenderer::render(const Scene& scene, const Eigen::Isometry3d& camera_in_table,
                           const PinholeModel& k, cv::Mat& image, double near_m) const {
  image.setTo(kBackground);
  const Eigen::Isometry3d cam_from_table = camera_in_table.inverse();
  const Eigen::Vector3d cam_pos = camera_in_table.translation();
  const double near = near_m;
  std::vector<Poly> polys;
  polys.reserve(scene.boxes.size() * 3 + 8);

  // The table is behind everything: drawn first, unsorted.
  if (cam_pos.z() > 0) {
    const double sx = 0.5 * scene.table_size_m.x(), sy = 0.5 * scene.table_size_m.y();
    const Eigen::Vector3d q[4] = {{-sx, -sy, 0}, {sx, -sy, 0}, {sx, sy, 0}, {-sx, sy, 0}};
    std::vector<Poly> table;
    add_face(table, cam_from_table, cam_pos, q, 4, Eigen::Vector3d::UnitZ(),
             shade(kTableColor, Eigen::Vector3d::UnitZ()));
    for (const auto& t : table) polys.push_back(t);
  }
  // The calibration board lies on the table: its paper and then its tags,
  // unsorted, right after it.
  if (scene.board_corners.size() == 4) {
    const Eigen::Vector3d q[4] = {scene.board_corners[0], scene.board_corners[1],
                                  scene.board_corners[2], scene.board_corners[3]};
    add_face(polys, cam_from_table, cam_pos, q, 4, Eigen::Vector3d::UnitZ(),
             shade(cv::Vec3b(235, 235, 235), Eigen::Vector3d::UnitZ()));
    for (std::size_t i = 0; i < scene.board_tags.size(); ++i) {
      const SceneDecal& d = scene.board_tags[i].decal;
      const double a = 0.5 * d.size_m * cells_ / (cells_ - 2);  // with white border
      const Eigen::Vector3d t[4] = {
          d.pose * Eigen::Vector3d(-a, -a, 0), d.pose * Eigen::Vector3d(a, -a, 0),
          d.pose * Eigen::Vector3d(a, a, 0), d.pose * Eigen::Vector3d(-a, a, 0)};
      add_face(polys, cam_from_table, cam_pos, t, 4, -(d.pose.linear().col(2)),
               cv::Scalar(255, 255, 255), 2 + static_cast<int>(i));
    }
  }
  const std::size_t first_sorted = polys.size();

  static const int kFaces[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1},
                                   {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
  static const int kNormals[6][3] = {{-1, 0, 0}, {1, 0, 0},  {0, -1, 0},
                                     {0, 1, 0},  {0, 0, -1}, {0, 0, 1}};
  // Depth of the face the decals lie on (the face most aligned with them).
  double decal_depth = std::numeric_limits<double>::quiet_NaN();
  const Eigen::Vector3d decal_normal = -scene.tag.pose.linear().col(2);
  std::vector<double> more_depth(scene.more_targets.size(),
                                 std::numeric_limits<double>::quiet_NaN());
  for (std::size_t bi = 0; bi < scene.boxes.size(); ++bi) {
    const auto& box = scene.boxes[bi];
    Eigen::Vector3d corners[8];
    const Eigen::Vector3d h = 0.5 * box.size_m;
    for (int i = 0; i < 8; ++i) {
      // Bit 2: x, bit 1: y, bit 0: z.
      const Eigen::Vector3d c((i & 4) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(),
                              (i & 1) ? h.z() : -h.z());
      corners[i] = box.pose * c;
    }
    for (int f = 0; f < 6; ++f) {
      const Eigen::Vector3d n =
          box.pose.linear() * Eigen::Vector3d(kNormals[f][0], kNormals[f][1], kNormals[f][2]);
      const Eigen::Vector3d q[4] = {corners[kFaces[f][0]], corners[kFaces[f][1]],
                                    corners[kFaces[f][2]], corners[kFaces[f][3]]};
      const std::size_t before = polys.size();
      add_face(polys, cam_from_table, cam_pos, q, 4, n, shade(box.color_bgr, n));
      if (static_cast<int>(bi) == scene.decal_box && polys.size() > before &&
          n.dot(decal_normal) > 0.9)
        decal_depth = polys.back().depth;
      for (std::size_t ti = 0; ti < scene.more_targets.size(); ++ti) {
        const SceneTargetDecals& t = scene.more_targets[ti];
        if (static_cast<int>(bi) == t.box && polys.size() > before &&
            n.dot(-t.tag.pose.linear().col(2)) > 0.9)
          more_depth[ti] = polys.back().depth;
      }
    }
  }
  if (scene.wedge_vertices.size() == 6) {
    // Vertices: 0..3 bottom (x-,y-),(x+,y-),(x+,y+),(x-,y+); 4,5 top edge at x+ (y-, y+).
    const auto& v = scene.wedge_vertices;
    const int faces[4][4] = {{0, 1, 4, -1}, {3, 5, 2, -1}, {1, 2, 5, 4}, {0, 4, 5, 3}};
    const int sizes[4] = {3, 3, 4, 4};
    for (int f = 0; f < 4; ++f) {
      Eigen::Vector3d q[4];
      for (int i = 0; i < sizes[f]; ++i) q[i] = v[faces[f][i]];
      Eigen::Vector3d n = (q[1] - q[0]).cross(q[2] - q[0]).normalized();
      Eigen::Vector3d centre = Eigen::Vector3d::Zero();
      for (int i = 0; i < sizes[f]; ++i) centre += q[i];
      centre /= sizes[f];
      Eigen::Vector3d mid = Eigen::Vector3d::Zero();
      for (const auto& p : v) mid += p;
      mid /= 6;
      if (n.dot(centre - mid) < 0) {
        n = -n;
        std::reverse(q, q + sizes[f]);
      }
      add_face(polys, cam_from_table, cam_pos, q, sizes[f], n, shade(kWedgeColor, n));
    }
  }
  if (scene.has_tag) {
    // Decals: drawn just after the face they lie on.
    const double bias = 0.004;
    {
      const double a = 0.5 * scene.marker.size_m;
      const Eigen::Vector3d q[4] = {scene.marker.pose * Eigen::Vector3d(-a, -a, 0),
                                    scene.marker.pose * Eigen::Vector3d(a, -a, 0),
                                    scene.marker.pose * Eigen::Vector3d(a, a, 0),
                                    scene.marker.pose * Eigen::Vector3d(-a, a, 0)};
      if (a > 0)
        add_face(polys, cam_from_table, cam_pos, q, 4, -(scene.marker.pose.linear().col(2)),
                 kMarkerColor, 1, bias);
    }
    {
      const double a = 0.5 * scene.tag.size_m * cells_ / (cells_ - 2);  // with white border
      const Eigen::Vector3d q[4] = {
          scene.tag.pose * Eigen::Vector3d(-a, -a, 0), scene.tag.pose * Eigen::Vector3d(a, -a, 0),
          scene.tag.pose * Eigen::Vector3d(a, a, 0), scene.tag.pose * Eigen::Vector3d(-a, a, 0)};
      add_face(polys, cam_from_table, cam_pos, q, 4, -(scene.tag.pose.linear().col(2)),
               cv::Scalar(255, 255, 255), 0, bias);
    }
  }
  // The other targets' decals, each after its own top face.
  for (std::size_t ti = 0; ti < scene.more_targets.size(); ++ti) {
    const SceneTargetDecals& t = scene.more_targets[ti];
    const int code = -2 - 2 * static_cast<int>(ti);
    const double bias = 0.004;
    const double am = 0.5 * t.marker.size_m;
    const Eigen::Vector3d qm[4] = {
        t.marker.pose * Eigen::Vector3d(-am, -am, 0), t.marker.pose * Eigen::Vector3d(am, -am, 0),
        t.marker.pose * Eigen::Vector3d(am, am, 0), t.marker.pose * Eigen::Vector3d(-am, am, 0)};
    if (am > 0)
      add_face(polys, cam_from_table, cam_pos, qm, 4, -(t.marker.pose.linear().col(2)),
               kMarkerColor, code, bias);
    const double at = 0.5 * t.tag.size_m * cells_ / (cells_ - 2);
    const Eigen::Vector3d qt[4] = {
        t.tag.pose * Eigen::Vector3d(-at, -at, 0), t.tag.pose * Eigen::Vector3d(at, -at, 0),
        t.tag.pose * Eigen::Vector3d(at, at, 0), t.tag.pose * Eigen::Vector3d(-at, at, 0)};
    add_face(polys, cam_from_table, cam_pos, qt, 4, -(t.tag.pose.linear().col(2)),
             cv::Scalar(255, 255, 255), code - 1, bias);
  }
  for (auto& p : polys) {
    if (p.decal > -2) continue;
    const std::size_t ti = static_cast<std::size_t>((-p.decal - 2) / 2);
    const bool tag = (-p.decal - 2) % 2 == 1;
    if (!std::isnan(more_depth[ti])) p.depth = more_depth[ti] - (tag ? 2e-9 : 1e-9);
  }
  if (!std::isnan(decal_depth)) {
    for (auto& p : polys) {
      if (p.decal == 1) {
        p.depth = decal_depth - 1e-9;  // marker, then tag, after their face
      } else if (p.decal == 0) {
        p.depth = decal_depth - 2e-9;
      }
    }
  }
  std::sort(polys.begin() + static_cast<std::ptrdiff_t>(first_sorted), polys.end(),
            [](const Poly& a, const Poly& b) { return a.depth > b.depth; });

  for (const Poly& poly : polys) {
    if (poly.decal <= -3 && (-poly.decal - 2) % 2 == 1) {
      bool in_front = true;
      for (int i = 0; i < 4; ++i) in_front = in_front && poly.p[i].z() > near;
      if (!in_front) continue;
      const int id = scene.more_targets[static_cast<std::size_t>((-poly.decal - 2) / 2)].tag_id;
      for (const auto& [tid, mips] : target_mips_)
        if (tid == id) draw_tag(poly, mips, k, image);
      continue;
    }
    if (poly.decal == 0 || poly.decal >= 2) {
      bool in_front = true;
      for (int i = 0; i < 4; ++i) in_front = in_front && poly.p[i].z() > near;
      if (!in_front) continue;
      if (poly.decal == 0) {
        if (scene.tag_id < 0 || scene.tag_id == tag_id_) {
          draw_tag(poly, tag_mips_, k, image);
        } else {
          for (const auto& [id, mips] : target_mips_)
            if (id == scene.tag_id) draw_tag(poly, mips, k, image);
        }
        continue;
      }
      const int id = scene.board_tags[static_cast<std::size_t>(poly.decal - 2)].id;
      for (const auto& [board_id, mips] : board_mips_)
        if (board_id == id) draw_tag(poly, mips, k, image);
      continue;
    }
    Eigen::Vector3d clipped[8];
    const int m = clip_near(poly.p.data(), poly.n, near, clipped);
    if (m < 3) continue;
    cv::Point pts[8];
    for (int i = 0; i < m; ++i) pts[i] = project_fixed(clipped[i], k);
    cv::fillConvexPoly(image, pts, m, poly.color, cv::LINE_8, kShift);
  }
}

CameraSensor::CameraSensor(const CameraOptions& camera, const NoiseProfile& noise, int tag_id,
                           std::uint64_t seed, const std::vector<int>& board_tag_ids,
                           const std::vector<int>& more_target_tag_ids)
    : camera_(camera),
      noise_(noise),
      k_(pinhole(camera)),
      renderer_(tag_id, board_tag_ids, more_target_tag_ids),
      rng_(seed) {
  const cv::Size size(camera.width_px, camera.height_px);
  distorted_ = false;
  for (double d : camera.distortion) distorted_ = distorted_ || d != 0;
  canvas_k_ = k_;
  canvas_size_ = size;
  if (distorted_) {
    // For every sensor pixel, where it looks in the ideal pinhole image.
    std::vector<cv::Point2f> pix;
    pix.reserve(static_cast<std::size_t>(size.area()));
    for (int v = 0; v < size.height; ++v)
      for (int u = 0; u < size.width; ++u)
        pix.emplace_back(static_cast<float>(u), static_cast<float>(v));
    const cv::Matx33d K(k_.fx, 0, k_.cx, 0, k_.fy, k_.cy, 0, 0, 1);
    std::vector<cv::Point2f> norm;
    cv::undistortPoints(
        pix, norm, K, camera.distortion, cv::noArray(), cv::noArray(),
        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 1e-9));
    double minu = 1e9, minv = 1e9, maxu = -1e9, maxv = -1e9;
    for (const auto& p : norm) {
      minu = std::min(minu, k_.fx * p.x + k_.cx);
      maxu = std::max(maxu, k_.fx * p.x + k_.cx);
      minv = std::min(minv, k_.fy * p.y + k_.cy);
      maxv = std::max(maxv, k_.fy * p.y + k_.cy);
    }
    const int left = std::max(0, static_cast<int>(std::ceil(-minu)) + 2);
    const int top = std::max(0, static_cast<int>(std::ceil(-minv)) + 2);
    const int right = std::max(0, static_cast<int>(std::ceil(maxu - (size.width - 1))) + 2);
    const int bottom = std::max(0, static_cast<int>(std::ceil(maxv - (size.height - 1))) + 2);
    canvas_size_ = cv::Size(size.width + left + right, size.height + top + bottom);
    canvas_k_.cx += left;
    canvas_k_.cy += top;
    cv::Mat mapx(size, CV_32FC1), mapy(size, CV_32FC1);
    for (int v = 0; v < size.height; ++v)
      for (int u = 0; u < size.width; ++u) {
        const auto& p = norm[static_cast<std::size_t>(v * size.width + u)];
        mapx.at<float>(v, u) = static_cast<float>(canvas_k_.fx * p.x + canvas_k_.cx);
        mapy.at<float>(v, u) = static_cast<float>(canvas_k_.fy * p.y + canvas_k_.cy);
      }
    cv::convertMaps(mapx, mapy, map1_, map2_, CV_16SC2);
  }
  canvas_.create(canvas_size_, CV_8UC3);
  if (noise.pixel_noise_sigma > 0) {
    noise_bank_.create(size.height * 2, size.width * 2, CV_16SC3);
    cv::RNG cvrng(seed ^ 0x9e3779b97f4a7c15ULL);
    cv::Mat f(noise_bank_.size(), CV_32FC3);
    cvrng.fill(f, cv::RNG::NORMAL, 0.0, noise.pixel_noise_sigma);
    f.convertTo(noise_bank_, CV_16SC3);
    double lo = 0, hi = 0;
    cv::minMaxLoc(noise_bank_.reshape(1), &lo, &hi);
    if (lo >= -128 && hi <= 127) noise_bank_.convertTo(noise_bank_, CV_8SC3);  // exact
  }
}

cv::Mat CameraSensor::render_ideal(const Scene& scene) const {
  cv::Mat img(camera_.height_px, camera_.width_px, CV_8UC3);
  renderer_.render(scene, scene.camera_in_table, k_, img, camera_.near_m);
  return img;
}

cv::Mat CameraSensor::capture(const Scene& scene, double gain) {
  // With a blur the exposure is made in a buffer kept between frames and
  // blurred into the fresh frame handed out (which spares cv::GaussianBlur
  // its copy of an in-place source); without one it is made in the frame.
  const bool blur = noise_.blur_sigma_px > 0;
  cv::Mat img;
  cv::Mat& exposure = blur ? exposure_ : img;
  if (distorted_) {
    renderer_.render(scene, scene.camera_in_table, canvas_k_, canvas_, camera_.near_m);
    cv::remap(canvas_, exposure, map1_, map2_, cv::INTER_LINEAR);
  } else {
    exposure.create(camera_.height_px, camera_.width_px, CV_8UC3);
    renderer_.render(scene, scene.camera_in_table, k_, exposure, camera_.near_m);
  }
  if (gain != 1.0) exposure.convertTo(exposure, -1, gain);
  if (blur) cv::GaussianBlur(exposure, img, cv::Size(0, 0), noise_.blur_sigma_px);
  if (!noise_bank_.empty()) {
    std::uniform_int_distribution<int> ox(0, img.cols - 1), oy(0, img.rows - 1);
    // Drawn as before (the two draws' order is the compiler's for the
    // constructor's arguments): the same offsets for a seed.
    const cv::Rect roi(ox(rng_), oy(rng_), img.cols, img.rows);
    if (noise_bank_.depth() == CV_8S) {
      add_saturated<std::int8_t>(img, noise_bank_, roi.x, roi.y);
    } else {
      add_saturated<std::int16_t>(img, noise_bank_, roi.x, roi.y);
    }
  }
  return img;
}

}  // namespace dock6d::world::sim
