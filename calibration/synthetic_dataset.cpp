// Synthetic calibration data with known truth (see synthetic_dataset.hpp).
#include "calibration/synthetic_dataset.hpp"

#include <apriltag/tag36h11.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "calibration/camera_model.hpp"
#include "skills/vision/pinhole_image.hpp"
#include "world/design_camera.hpp"
#include "world/kinematics/chain_kinematics.hpp"

namespace dock6d::calibration {
namespace {

using skills::vision::project_points;

Eigen::Vector3d random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0, 1);
  Eigen::Vector3d v(n(rng), n(rng), n(rng));
  return v.normalized();
}

Pose rotation_about(const Eigen::Vector3d& axis, double angle) {
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  return p;
}

}  // namespace

Board make_tag_board(const TagBoardLayout& l) {
  Board b;
  const double pitch = l.tag_size_m + l.gap_m;
  const double s = l.tag_size_m / 2;
  for (int r = 0; r < l.rows; ++r)
    for (int c = 0; c < l.columns; ++c) {
      const double x = (c - (l.columns - 1) / 2.0) * pitch;
      const double y = (r - (l.rows - 1) / 2.0) * pitch;
      BoardTag t;
      t.id = l.first_id + r * l.columns + c;
      // Detector order: tag (-s,+s), (+s,+s), (+s,-s), (-s,-s).
      t.corners_m = {Eigen::Vector3d(x - s, y + s, 0), Eigen::Vector3d(x + s, y + s, 0),
                     Eigen::Vector3d(x + s, y - s, 0), Eigen::Vector3d(x - s, y - s, 0)};
      b.tags.push_back(t);
    }
  return b;
}

world::CameraIntrinsics nominal_camera() {
  world::CameraIntrinsics k = world::design_camera();
  k.distortion = {0, 0, 0, 0, 0};
  return k;
}

BoardView project_board(const Board& board, const world::CameraIntrinsics& camera,
                        const Pose& camera_T_board, int pose_index, bool all_tags) {
  BoardView v;
  v.pose_index = pose_index;
  for (const auto& t : board.tags) {
    if (!all_tags && !tag_in_view(t, camera, camera_T_board)) continue;
    std::vector<cv::Point3d> pts;
    for (const auto& c : t.corners_m) pts.emplace_back(c.x(), c.y(), c.z());
    const auto px = project_points(camera, camera_T_board, pts, true);
    TagCorners tc;
    tc.tag_id = t.id;
    for (int c = 0; c < 4; ++c) {
      tc.board_m[c] = t.corners_m[c];
      tc.px[c] = Eigen::Vector2d(px[c].x, px[c].y);
    }
    v.tags.push_back(tc);
  }
  return v;
}

void add_corner_noise(BoardView& view, double sigma_px, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0, sigma_px);
  for (auto& t : view.tags)
    for (auto& p : t.px) p += Eigen::Vector2d(n(rng), n(rng));
}

bool tag_in_view(const BoardTag& tag, const world::CameraIntrinsics& camera,
                 const Pose& camera_T_board, double margin_px, double min_depth_m) {
  // The black border and the white cell around it (1.25 x the border).
  const Eigen::Vector3d centre =
      0.25 * (tag.corners_m[0] + tag.corners_m[1] + tag.corners_m[2] + tag.corners_m[3]);
  std::vector<cv::Point3d> pts;
  for (const auto& c : tag.corners_m) {
    const Eigen::Vector3d m = centre + (c - centre) * 1.25;
    if ((camera_T_board * m).z() < min_depth_m) return false;
    pts.emplace_back(m.x(), m.y(), m.z());
  }
  for (const auto& p : project_points(camera, camera_T_board, pts, true))
    if (p.x < margin_px || p.y < margin_px || p.x > camera.width_px - 1 - margin_px ||
        p.y > camera.height_px - 1 - margin_px)
      return false;
  return true;
}

bool board_in_view(const Board& board, const world::CameraIntrinsics& camera,
                   const Pose& camera_T_board, int min_tags, double max_obliquity_deg) {
  const Eigen::Vector3d normal = camera_T_board.linear().col(2);  // into the board
  const Eigen::Vector3d centre = camera_T_board.translation();
  // The board faces the camera: its normal (into the board) points away.
  if (normal.dot(centre.normalized()) < std::cos(max_obliquity_deg * M_PI / 180)) return false;
  int n = 0;
  for (const auto& t : board.tags) n += tag_in_view(t, camera, camera_T_board) ? 1 : 0;
  return n >= min_tags;
}

Pose perturb_pose(const Pose& pose, double sigma_rot_rad, double sigma_trans_m,
                  std::mt19937_64& rng) {
  std::normal_distribution<double> n(0, 1);
  double d[6];
  for (int i = 0; i < 3; ++i) d[i] = sigma_rot_rad * n(rng);
  for (int i = 3; i < 6; ++i) d[i] = sigma_trans_m * n(rng);
  return apply_delta(pose, d);
}

BoardRenderer::BoardRenderer(const Board& board, const world::CameraIntrinsics& camera)
    : BoardRenderer(board, camera, Options{}) {}

BoardRenderer::BoardRenderer(const Board& board, const world::CameraIntrinsics& camera,
                             Options options)
    : board_(board), camera_(camera), options_(options), family_(tag36h11_create()) {
  for (const auto& t : board_.tags)
    textures_.push_back(skills::vision::tag_cells(family_, t.id, options_.white, options_.black));
  bool distorted = false;
  for (double d : camera_.distortion) distorted = distorted || d != 0;
  if (distorted)
    map_ = skills::vision::distortion_map(
        camera_, cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 1e-7));
}

BoardRenderer::~BoardRenderer() {
  if (family_) tag36h11_destroy(family_);
}

cv::Mat BoardRenderer::render(const Pose& camera_T_board, unsigned noise_seed) const {
  const int s = options_.supersample;
  const world::CameraIntrinsics& k = camera_;
  cv::Mat big(k.height_px * s, k.width_px * s, CV_8UC1, cv::Scalar(options_.background));
  auto to_big = [&](const std::vector<cv::Point3d>& pts) {
    std::vector<cv::Point2f> out;
    for (const auto& p : project_points(k, camera_T_board, pts, false))
      out.emplace_back(float((p.x + 0.5) * s - 0.5), float((p.y + 0.5) * s - 0.5));
    return out;
  };
  // The white board: the tags' extent plus a margin of one tag cell.
  double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
  for (const auto& t : board_.tags)
    for (const auto& c : t.corners_m) {
      x0 = std::min(x0, c.x());
      y0 = std::min(y0, c.y());
      x1 = std::max(x1, c.x());
      y1 = std::max(y1, c.y());
    }
  const double margin = board_.tag_size_m() / 8 * 3;
  {
    const auto q = to_big({{x0 - margin, y0 - margin, 0},
                           {x1 + margin, y0 - margin, 0},
                           {x1 + margin, y1 + margin, 0},
                           {x0 - margin, y1 + margin, 0}});
    std::vector<cv::Point> poly;
    for (const auto& p : q) poly.emplace_back(cvRound(p.x * 16), cvRound(p.y * 16));
    cv::fillConvexPoly(big, poly, cv::Scalar(options_.white), cv::LINE_AA, 4);
  }
  for (std::size_t i = 0; i < board_.tags.size(); ++i) {
    const BoardTag& t = board_.tags[i];
    const cv::Mat& cells = textures_[i];
    const int n = cells.cols;            // total width in cells (10 for tag36h11)
    const double scale = double(n) / 8;  // whole texture / black border
    const Eigen::Vector3d c =
        0.25 * (t.corners_m[0] + t.corners_m[1] + t.corners_m[2] + t.corners_m[3]);
    // Texture corners: top-left, top-right, bottom-right, bottom-left as
    // printed = tag (-s,-s), (+s,-s), (+s,+s), (-s,+s) = detector corners 3, 2, 1, 0.
    std::vector<cv::Point3d> outer;
    for (int ci : {3, 2, 1, 0}) {
      const Eigen::Vector3d p = c + (t.corners_m[ci] - c) * scale;
      outer.emplace_back(p.x(), p.y(), p.z());
    }
    skills::vision::draw_cells(cells, to_big(outer), big);
  }
  cv::Mat img;
  cv::resize(big, img, cv::Size(k.width_px, k.height_px), 0, 0, cv::INTER_AREA);
  if (!map_.empty()) skills::vision::apply_distortion(map_, cv::Scalar(options_.background), img);
  if (options_.noise_sigma > 0)
    skills::vision::add_pixel_noise(options_.noise_sigma, noise_seed, img);
  return img;
}

HandEyeScene make_hand_eye_scene(std::uint64_t seed, int views) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  HandEyeScene s;
  // The mount: the arm's nominal one (60 mm beside the dock, 20 mm behind,
  // looking along it, turned 90 deg), off by ~1.5 deg and ~3 mm.
  Pose mount = Pose::Identity();
  mount.translation() = Eigen::Vector3d(0.060, 0, -0.020);
  mount.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  s.ee_T_camera = mount * rotation_about(random_unit(rng), 1.5 * M_PI / 180);
  s.ee_T_camera.translation() += 3e-3 * random_unit(rng);
  // The board on the table, face up (its z, into the board, points down).
  s.base_T_board = Pose::Identity();
  s.base_T_board.linear() =
      Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix() *
      Eigen::AngleAxisd(0.3 * u(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  s.base_T_board.translation() = Eigen::Vector3d(0.05 * u(rng), 0.05 * u(rng), -0.70);
  int tries = 0;
  while (static_cast<int>(s.base_T_ee.size()) < views) {
    if (++tries > 200000) throw std::runtime_error("make_hand_eye_scene: too few visible views");
    // A camera above the board, looking at a point near its centre.
    const double off = 50 * M_PI / 180 * std::sqrt(std::abs(u(rng)));
    const double az = M_PI * u(rng);
    const double dist = 0.35 + 0.10 * u(rng);
    const Eigen::Vector3d dir_board(std::sin(off) * std::cos(az), std::sin(off) * std::sin(az),
                                    -std::cos(off));  // from the board towards the camera
    const Eigen::Vector3d target_board(0.08 * u(rng), 0.06 * u(rng), 0);
    const Eigen::Vector3d cam_board = target_board + dist * dir_board;
    const Eigen::Vector3d z = (target_board - cam_board).normalized();
    Eigen::Vector3d x = Eigen::Vector3d::UnitX() - z * z.x();
    x.normalize();
    Eigen::Matrix3d r;
    r.col(0) = x;
    r.col(1) = z.cross(x);
    r.col(2) = z;
    Pose board_T_cam = Pose::Identity();
    board_T_cam.linear() =
        r * Eigen::AngleAxisd(0.5 * u(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    board_T_cam.translation() = cam_board;
    if (!board_in_view(s.board, s.camera, board_T_cam.inverse())) continue;
    s.base_T_ee.push_back(s.base_T_board * board_T_cam * s.ee_T_camera.inverse());
  }
  return s;
}

Pose ChainTruth::camera_pose(const Eigen::VectorXd& q_reported) const {
  const world::kinematics::ChainKinematics kin(chain);
  return kin.camera(q_reported + joint_offsets_rad);
}

ChainTruth make_chain_truth(const world::model::Chain& nominal,
                            const world::CameraIntrinsics& nominal_camera, std::uint64_t seed,
                            const ChainTruthOptions& o) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::normal_distribution<double> n(0, 1);
  ChainTruth t;
  t.chain = nominal;
  t.chain.camera_in_end_dock = nominal.camera_in_end_dock *
                               rotation_about(random_unit(rng), o.mount_rotation_deg * M_PI / 180);
  t.chain.camera_in_end_dock.translation() += o.mount_translation_m * random_unit(rng);
  for (std::size_t m = 1; m < t.chain.connections.size(); ++m)
    t.chain.connections[m] =
        perturb_pose(nominal.connections[m], o.connection_sigma_rad, o.connection_sigma_m, rng);
  t.joint_offsets_rad.resize(nominal.dof());
  for (int j = 0; j < nominal.dof(); ++j) t.joint_offsets_rad[j] = o.offset_sigma_rad * n(rng);
  t.camera = nominal_camera;
  t.camera.fx *= 1 + o.focal_fraction * u(rng);
  t.camera.fy *= 1 + o.focal_fraction * u(rng);
  t.camera.cx += o.principal_px * u(rng);
  t.camera.cy += o.principal_px * u(rng);
  t.camera.distortion = {o.k1_mean + o.k1_spread * u(rng), 0, 0, 0, 0};
  // The board on the table under the hanging arm's camera, face up.
  const world::kinematics::ChainKinematics kin(t.chain);
  const Pose cam0 = kin.camera(t.joint_offsets_rad);
  t.base_T_board = Pose::Identity();
  t.base_T_board.linear() =
      Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix() *
      Eigen::AngleAxisd(0.3 * u(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.base_T_board.translation() = Eigen::Vector3d(cam0.translation().x() + 0.02 * u(rng),
                                                 cam0.translation().y() + 0.02 * u(rng),
                                                 cam0.translation().z() - o.board_distance_m);
  return t;
}

std::vector<Eigen::VectorXd> sample_chain_views(const ChainTruth& truth, const Board& board,
                                                int count, std::uint64_t seed, double range_rad) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const world::kinematics::ChainKinematics kin(truth.chain);
  std::vector<Eigen::VectorXd> out;
  Eigen::VectorXd q(kin.dof());
  for (int tries = 0; static_cast<int>(out.size()) < count; ++tries) {
    if (tries > 200000) throw std::runtime_error("sample_chain_views: too few visible views");
    for (int j = 0; j < kin.dof(); ++j) q[j] = range_rad * u(rng);
    const Pose cam = kin.camera(q + truth.joint_offsets_rad);
    if (!board_in_view(board, truth.camera, cam.inverse() * truth.base_T_board)) continue;
    out.push_back(q);
  }
  return out;
}

ChainTruth fold_held_offsets(const ChainTruth& truth, const std::vector<int>& held_joints) {
  ChainTruth t = truth;
  const auto& chain = truth.chain;
  std::vector<int> first(chain.modules.size());
  int k = 0;
  for (std::size_t m = 0; m < chain.modules.size(); ++m) {
    first[m] = k;
    k += chain.modules[m].dof();
  }
  const int dof = k;
  for (int j : held_joints) {
    const double d = truth.joint_offsets_rad[j];
    std::size_t m = 0;
    while (m + 1 < chain.modules.size() && first[m + 1] <= j) ++m;
    const int local = j - first[m];
    const auto& mod = chain.modules[m];
    const Pose rot = rotation_about(mod.joints[local].axis, d);
    if (j == 0) {
      // base_mount * origin * R(q + d) ...: the board moves by the inverse turn.
      const Pose a = chain.base_mount * mod.joints[0].origin;
      t.base_T_board = a * rot.inverse() * a.inverse() * t.base_T_board;
    } else if (j == dof - 1) {
      t.chain.camera_in_end_dock =
          mod.dock_b.inverse() * rot * mod.dock_b * t.chain.camera_in_end_dock;
    } else if (local == mod.dof() - 1) {
      t.chain.connections[m + 1] =
          mod.dock_b.inverse() * rot * mod.dock_b * t.chain.connections[m + 1];
    } else if (local == 0 && m > 0) {
      const Pose o = mod.joints[0].origin;
      t.chain.connections[m] = t.chain.connections[m] * o * rot * o.inverse();
    } else {
      throw std::invalid_argument("fold_held_offsets: joint " + std::to_string(j) +
                                  " has no free transform beside it");
    }
    t.joint_offsets_rad[j] = 0;
  }
  return t;
}

}  // namespace dock6d::calibration
