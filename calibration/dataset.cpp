// Reading and writing calibration dataset folders (see dataset.hpp).
#include "calibration/dataset.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <stdexcept>

#include "calibration/calibration_error.hpp"
#include "calibration/yaml_fields.hpp"

namespace dock6d::calibration {
namespace fs = std::filesystem;

const BoardTag* Board::find(int id) const {
  for (const auto& t : tags)
    if (t.id == id) return &t;
  return nullptr;
}

double Board::tag_size_m() const {
  if (tags.empty()) return 0;
  return (tags[0].corners_m[1] - tags[0].corners_m[0]).norm();
}

std::array<double, 16> to_row_major(const Pose& pose) {
  std::array<double, 16> out{};
  const Eigen::Matrix4d m = pose.matrix();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out[r * 4 + c] = m(r, c);
  return out;
}

std::optional<Pose> from_row_major(const std::vector<double>& m, double tol) {
  if (m.size() != 16) return std::nullopt;
  Eigen::Matrix4d mat;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) mat(r, c) = m[r * 4 + c];
  if (std::abs(mat(3, 0)) > tol || std::abs(mat(3, 1)) > tol || std::abs(mat(3, 2)) > tol ||
      std::abs(mat(3, 3) - 1) > tol)
    return std::nullopt;
  const Eigen::Matrix3d r = mat.topLeftCorner<3, 3>();
  if ((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > tol || r.determinant() < 0)
    return std::nullopt;
  Pose p = Pose::Identity();
  // Re-orthonormalise what was printed to finite precision.
  p.linear() = Eigen::Quaterniond(r).normalized().toRotationMatrix();
  p.translation() = mat.topRightCorner<3, 1>();
  return p;
}

world::CameraIntrinsics read_camera_file(const std::string& path) {
  Fields f = Fields::of_file(path, "camera.yaml");
  world::CameraIntrinsics k;
  k.width_px = f.integer("width", 1, 100000);
  k.height_px = f.integer("height", 1, 100000);
  k.fx = f.number("fx", 1e-6);
  k.fy = f.number("fy", 1e-6);
  k.cx = f.number("cx");
  k.cy = f.number("cy");
  k.distortion = f.numbers("distortion", 5);
  f.finish();
  return k;
}

BasePivot read_rig_file(const std::string& path) {
  Fields f = Fields::of_file(path, "rig.yaml");
  BasePivot p;
  p.point_m = f.vector3("pivot_point_m");
  p.axis = f.vector3("pivot_axis");
  if (!(p.axis.norm() > 1e-9))
    fail_at(path, f.required("pivot_axis"), "pivot_axis is zero, expected the axis' direction");
  f.finish();
  p.axis.normalize();
  return p;
}

GearPlay read_gear_play_file(const std::string& path) {
  Fields f = Fields::of_file(path, "gear_play.yaml");
  GearPlay g;
  g.gravity_m_s2 = f.vector3("gravity_m_s2");
  g.unloaded_torque_nm = f.number("unloaded_torque_nm", 0);
  g.approach_side = f.integer("approach_side", -1, 1);
  if (g.approach_side == 0)
    fail_at(path, f.required("approach_side"),
            "approach_side is 0, expected -1 (poses reached from below) or +1 (from above)");
  g.approach_against_load = f.flag("approach_against_load", false);
  f.finish();
  return g;
}

Board read_board_file(const std::string& path) {
  Fields f = Fields::of_file(path, "board.yaml");
  Board b;
  b.family = f.text("family");
  if (b.family != "tag36h11")
    fail_at(path, f.required("family"),
            fmt::format("family '{}' is not supported, expected tag36h11", b.family));
  const YAML::Node tags = f.sequence("tags");
  f.finish();
  std::set<int> ids;
  for (std::size_t i = 0; i < tags.size(); ++i) {
    Fields t(tags[i], path, fmt::format("tags[{}]", i));
    BoardTag tag;
    tag.id = t.integer("id", 0, 586);  // tag36h11 has 587 codes
    if (!ids.insert(tag.id).second)
      fail_at(path, t.required("id"),
              fmt::format("tag id {} appears twice, expected unique ids", tag.id));
    const YAML::Node corners = t.required("corners_m");
    if (!corners.IsSequence() || corners.size() != 4)
      fail_at(path, corners,
              fmt::format("tags[{}].corners_m is not a list of 4 corners, expected "
                          "[[x, y, z], [x, y, z], [x, y, z], [x, y, z]]",
                          i));
    for (int c = 0; c < 4; ++c) {
      const auto v = number_list(corners[c], path, fmt::format("tags[{}].corners_m[{}]", i, c), 3);
      tag.corners_m[c] = Eigen::Vector3d(v[0], v[1], v[2]);
    }
    const double e = (tag.corners_m[1] - tag.corners_m[0]).norm();
    if (!(e > 1e-4))
      fail_at(path, corners,
              fmt::format("tags[{}].corners_m has coincident corners, expected a square", i));
    t.finish();
    b.tags.push_back(tag);
  }
  return b;
}

Dataset read_dataset(const std::string& dir, PoseKind kind) {
  if (!fs::is_directory(dir))
    throw DataError(dir +
                    ":1:1: not a folder, expected a dataset folder with camera.yaml, "
                    "board.yaml, poses.yaml and the images");
  Dataset d;
  d.dir = dir;
  d.camera = read_camera_file((fs::path(dir) / "camera.yaml").string());
  d.board = read_board_file((fs::path(dir) / "board.yaml").string());
  if (const fs::path rig = fs::path(dir) / "rig.yaml"; fs::exists(rig))
    d.base_pivot = read_rig_file(rig.string());
  if (const fs::path play = fs::path(dir) / "gear_play.yaml"; fs::exists(play))
    d.gear_play = read_gear_play_file(play.string());
  const std::string path = (fs::path(dir) / "poses.yaml").string();
  Fields top = Fields::of_file(path, "poses.yaml");
  const YAML::Node poses = top.sequence("poses");
  top.finish();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const std::string what = fmt::format("poses[{}]", i);
    Fields f(poses[i], path, what);
    PoseRecord r;
    r.where = where(path, poses[i]);
    r.image = f.text("image");
    r.image_path = (fs::path(dir) / r.image).string();
    if (!fs::is_regular_file(r.image_path))
      fail_at(path, f.required("image"),
              fmt::format("{}.image '{}' does not exist, expected an image file beside poses.yaml",
                          what, r.image));
    const YAML::Node ee = f.optional("base_T_ee");
    const YAML::Node q = f.optional("joints_rad");
    if (kind == PoseKind::kEndEffector) {
      const YAML::Node m = f.required("base_T_ee");
      const auto v = number_list(m, path, what + ".base_T_ee", 16);
      const auto p = from_row_major(v);
      if (!p)
        fail_at(path, m,
                what +
                    ".base_T_ee is not a rigid transform, expected a row-major 4x4 "
                    "[R t; 0 0 0 1] with R orthonormal");
      r.base_T_ee = *p;
    }
    if (kind == PoseKind::kJoints) {
      const YAML::Node m = f.required("joints_rad");
      const auto v = number_list(m, path, what + ".joints_rad", -1);
      if (v.empty()) fail_at(path, m, what + ".joints_rad is empty, expected the joint angles");
      r.joints_rad = Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<int>(v.size()));
      if (!d.poses.empty() && d.poses[0].joints_rad.size() != r.joints_rad.size())
        fail_at(path, m,
                fmt::format("{}.joints_rad has {} angles, expected {} as in poses[0]", what,
                            v.size(), d.poses[0].joints_rad.size()));
    }
    (void)ee;
    (void)q;
    f.finish();
    d.poses.push_back(std::move(r));
  }
  return d;
}

std::string yaml_numbers(const double* v, int n) {
  std::string s = "[";
  for (int i = 0; i < n; ++i) s += (i ? ", " : "") + fmt::format("{:.17g}", v[i]);
  return s + "]";
}

namespace {

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path);
}

std::string camera_yaml(const world::CameraIntrinsics& k) {
  std::vector<double> dist = k.distortion;
  dist.resize(5, 0.0);
  return fmt::format(
      "# Camera intrinsics (calibration/README.md): pinhole + Brown-Conrady k1 k2 p1 p2 k3.\n"
      "width: {}\nheight: {}\nfx: {:.17g}\nfy: {:.17g}\ncx: {:.17g}\ncy: {:.17g}\n"
      "distortion: {}\n",
      k.width_px, k.height_px, k.fx, k.fy, k.cx, k.cy, yaml_numbers(dist.data(), 5));
}

std::string board_yaml(const Board& b) {
  std::string s =
      "# Tag board (calibration/README.md): corners in the board frame (m), detector order.\n"
      "family: " +
      b.family + "\ntags:\n";
  for (const auto& t : b.tags) {
    s += fmt::format("  - id: {}\n    corners_m: [", t.id);
    for (int c = 0; c < 4; ++c) s += (c ? ", " : "") + yaml_numbers(t.corners_m[c].data(), 3);
    s += "]\n";
  }
  return s;
}

}  // namespace

DatasetWriter::DatasetWriter(std::string dir, const world::CameraIntrinsics& camera,
                             const Board& board)
    : dir_(std::move(dir)) {
  fs::create_directories(dir_);
  write_text((fs::path(dir_) / "camera.yaml").string(), camera_yaml(camera));
  write_text((fs::path(dir_) / "board.yaml").string(), board_yaml(board));
}

std::string DatasetWriter::save_image(const cv::Mat& image) {
  const std::string name = fmt::format("view_{:03d}.png", entries_.size());
  if (!cv::imwrite((fs::path(dir_) / name).string(), image))
    throw std::runtime_error("cannot write " + (fs::path(dir_) / name).string());
  return name;
}

void DatasetWriter::add_view(const cv::Mat& image, const Pose& base_T_ee) {
  const std::string name = save_image(image);
  const auto m = to_row_major(base_T_ee);
  entries_.push_back(
      fmt::format("  - image: {}\n    base_T_ee: {}\n", name, yaml_numbers(m.data(), 16)));
}

void DatasetWriter::add_view(const cv::Mat& image, const Eigen::VectorXd& joints_rad) {
  const std::string name = save_image(image);
  entries_.push_back(fmt::format("  - image: {}\n    joints_rad: {}\n", name,
                                 yaml_numbers(joints_rad.data(), int(joints_rad.size()))));
}

void DatasetWriter::set_base_pivot(const BasePivot& p) {
  write_text((fs::path(dir_) / "rig.yaml").string(),
             "# The arm's base turns about this axis between the views (arm-base frame;\n"
             "# calibration/README.md): each view gets its own angle about it.\n"
             "pivot_point_m: " +
                 yaml_numbers(p.point_m.data(), 3) +
                 "\npivot_axis: " + yaml_numbers(p.axis.data(), 3) + "\n");
}

void DatasetWriter::set_gear_play(const GearPlay& g) {
  write_text(
      (fs::path(dir_) / "gear_play.yaml").string(),
      "# The joints have gear play, the encoders on the motor side (calibration/README.md):\n"
      "# each joint's half play is estimated, the side from its load or the approach.\n"
      "gravity_m_s2: " +
          yaml_numbers(g.gravity_m_s2.data(), 3) +
          fmt::format(
              "\nunloaded_torque_nm: {:.17g}\napproach_side: {}\napproach_against_load: {}\n",
              g.unloaded_torque_nm, g.approach_side, g.approach_against_load));
}

void DatasetWriter::finish() {
  std::string s =
      "# Views (calibration/README.md): one image and its reported pose each.\nposes:\n";
  for (const auto& e : entries_) s += e;
  write_file_atomically((fs::path(dir_) / "poses.yaml").string(), s);
}

void write_file_atomically(const std::string& path, const std::string& text) {
  const fs::path target(path);
  const fs::path tmp = target.parent_path() / fmt::format(".{}.tmp.{}", target.filename().string(),
                                                          static_cast<long>(::getpid()));
  {
    std::ofstream out(tmp);
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
    out << text;
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw std::runtime_error("cannot write " + tmp.string());
    }
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error("cannot write " + path + " (rename failed)");
  }
}

}  // namespace dock6d::calibration
