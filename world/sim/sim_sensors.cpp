// What the robot senses (see sim_world_impl.hpp): encoders (on the motor
// side of the gear play, with noise and resolution), the wheel's speed,
// camera frames (captured at the camera's rate with drops and exposure
// jitter, delivered after the latency, rendered when asked) and the scene
// they are rendered from.
#include <algorithm>

#include "world/sim/sim_world_impl.hpp"

namespace dock6d::world::sim {

using namespace detail;

namespace {
const cv::Vec3b kArmColor(40, 140, 230);
const cv::Vec3b kTargetColor(190, 120, 70);
const cv::Vec3b kRigColor(70, 70, 70);
const cv::Vec3b kModuleAColor(40, 110, 200);
const cv::Vec3b kWheelColor(40, 40, 200);
const cv::Vec3b kPostColor(110, 110, 110);
}  // namespace

Iso tag_in_target_dock(const TargetModuleOptions& t) {
  // Tag frame: x right, y down, z into the face; the face normal is dock z.
  Iso p = Iso::Identity();
  p.translation() = Vec3(t.tag_center_in_dock_m.x(), t.tag_center_in_dock_m.y(), 0.0002);
  p.linear() = (Eigen::AngleAxisd(t.tag_yaw_deg * kDeg, Vec3::UnitZ()) *
                Eigen::AngleAxisd(M_PI, Vec3::UnitX()))
                   .toRotationMatrix();
  return p;
}

Iso marker_in_target_dock(const TargetModuleOptions& t) {
  Iso p = Iso::Identity();
  p.translation() = Vec3(t.marker_center_in_dock_m.x(), t.marker_center_in_dock_m.y(), 0.0002);
  p.linear() = Eigen::AngleAxisd(M_PI, Vec3::UnitX()).toRotationMatrix();
  return p;
}

Iso SimWorld::Impl::arm_end_dock() const {
  return link_pose(arm_links[static_cast<std::size_t>(end_link)]) *
         opt.arm.chain.modules.back().dock_b;
}

Iso SimWorld::Impl::end_dock() const {
  if (aggregated) return link_pose(target_links.back()) * opt.target_module.module.dock_b;
  if (!carried_links.empty())
    return link_pose(carried_links.back()) * opt.target_module.module.dock_b;
  return arm_end_dock();
}

Iso SimWorld::Impl::camera_pose() const { return arm_end_dock() * true_camera_mount; }

double SimWorld::Impl::true_angle(int i) const {
  return dJointGetHingeAngle(joints[static_cast<std::size_t>(i)].joint);
}

void SimWorld::Impl::capture_if_due() {
  const double t = now();
  if (t + 1e-9 < next_capture) return;
  next_capture += 1.0 / opt.camera.fps;
  PendingFrame f;
  f.scene = scene();
  f.stamp = t;
  f.sequence = frame_sequence++;
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> n(0, 1);
  f.dropped = u(frame_rng) < opt.noise.frame_drop_probability;
  f.gain = opt.noise.exposure_gain * std::max(0.1, 1 + opt.noise.exposure_jitter * n(frame_rng));
  pending.push_back(std::move(f));
  // Keep at most one second beyond the latency.
  while (!pending.empty() && pending.front().stamp < t - opt.noise.camera_latency_s - 1.0)
    pending.pop_front();
}

Scene SimWorld::Impl::scene() const {
  Scene sc;
  sc.time_s = now();
  sc.table_size_m = opt.table.size_m;
  const Iso rig = body_pose(bodies[0]);
  const double R = opt.bar.half_length_m, s = opt.bar.section_m;
  sc.boxes.push_back({rig * rig_parts[0], Vec3(2 * R, s, s), kRigColor});
  sc.boxes.push_back({rig * rig_parts[1], opt.system_a.module_size_m, kModuleAColor});
  const Iso wheel = body_pose(bodies[1]);
  const double r = opt.system_a.wheel_radius_m;
  sc.boxes.push_back({wheel, Vec3(2 * r, 0.012, 0.012), kWheelColor});
  sc.boxes.push_back({wheel * translation(Vec3(r, 0, 0)), Vec3(0.03, 0.03, 0.03), kWheelColor});
  sc.boxes.push_back({wheel * translation(Vec3(-r, 0, 0)), Vec3(0.03, 0.03, 0.03), kWheelColor});
  const double H = opt.pivot.height_m;
  sc.boxes.push_back(
      {translation(Vec3(0, 0, (H - s / 2) / 2)), Vec3(0.03, 0.03, H - s / 2), kPostColor});
  for (const auto& l : arm_links)
    if ((l.spec.box_size_m.array() > 0).all())
      sc.boxes.push_back({link_pose(l) * l.spec.box_center, l.spec.box_size_m, kArmColor});
  for (std::size_t k = 0; k < target_links.size(); ++k) {
    const auto& l = target_links[k];
    if (!(l.spec.box_size_m.array() > 0).all()) continue;
    if (k == 0) sc.decal_box = static_cast<int>(sc.boxes.size());  // the top plate
    sc.boxes.push_back({link_pose(l) * l.spec.box_center, l.spec.box_size_m, kTargetColor});
  }
  sc.wedge_vertices = wedge_vertices;
  // A several-target world: the modules aggregated before the current target
  // (their printed faces are mated to the arm: no decals) and the targets
  // still waiting, each with its tag and marker.
  for (const auto& l : carried_links)
    if ((l.spec.box_size_m.array() > 0).all())
      sc.boxes.push_back({link_pose(l) * l.spec.box_center, l.spec.box_size_m, kTargetColor});
  for (const auto& w : waiting) {
    SceneTargetDecals d;
    d.tag_id = w.tag_id;
    for (std::size_t k = 0; k < w.links.size(); ++k) {
      const auto& l = w.links[k];
      if (!(l.spec.box_size_m.array() > 0).all()) continue;
      if (k == 0) d.box = static_cast<int>(sc.boxes.size());
      sc.boxes.push_back({link_pose(l) * l.spec.box_center, l.spec.box_size_m, kTargetColor});
    }
    const Iso dock = link_pose(w.links[0]);
    d.tag.pose = dock * tag_in_target_dock(opt.target_module);
    d.tag.size_m = opt.target_module.tag_size_m;
    d.marker.pose = dock * marker_in_target_dock(opt.target_module);
    d.marker.size_m = opt.target_module.marker_size_m;
    sc.more_targets.push_back(d);
  }
  const Iso td = target_dock();
  sc.has_tag = true;
  sc.tag_id = target_tag_id;
  sc.tag.pose = td * tag_in_target_dock(opt.target_module);
  sc.tag.size_m = opt.target_module.tag_size_m;
  sc.marker.pose = td * marker_in_target_dock(opt.target_module);
  sc.marker.size_m = opt.target_module.marker_size_m;
  if (opt.calibration_board) {
    const CalibrationBoardOptions& b = *opt.calibration_board;
    const Iso board = board_in_table(b);
    const double hx = 0.5 * (b.columns * b.tag_size_m + (b.columns - 1) * b.gap_m) + b.margin_m;
    const double hy = 0.5 * (b.rows * b.tag_size_m + (b.rows - 1) * b.gap_m) + b.margin_m;
    // Counter-clockwise seen from above (the face's normal is the table's z).
    for (const Vec3& c : {Vec3(-hx, hy, 0), Vec3(hx, hy, 0), Vec3(hx, -hy, 0), Vec3(-hx, -hy, 0)})
      sc.board_corners.push_back(board * Vec3(c.x(), c.y(), 0.0001));
    for (int r = 0; r < b.rows; ++r)
      for (int c = 0; c < b.columns; ++c) {
        SceneBoardTag t;
        t.id = b.first_id + r * b.columns + c;
        const Eigen::Vector2d at = b.tag_center_m(r, c);
        t.decal.pose = board * translation(Vec3(at.x(), at.y(), 0));
        t.decal.size_m = b.tag_size_m;
        sc.board_tags.push_back(t);
      }
  }
  sc.camera_in_table = camera_pose();
  return sc;
}

Eigen::VectorXd SimWorld::true_joint_positions() const {
  Eigen::VectorXd q(static_cast<Eigen::Index>(impl_->joints.size()));
  for (std::size_t i = 0; i < impl_->joints.size(); ++i)
    q[static_cast<Eigen::Index>(i)] = impl_->true_angle(static_cast<int>(i));
  return q;
}

Eigen::VectorXd SimWorld::joint_positions() const {
  auto& I = *impl_;
  const auto& N = I.opt.noise;
  const double play = 0.5 * N.backlash_deg * kDeg;
  std::normal_distribution<double> n(0, 1);
  Eigen::VectorXd q(static_cast<Eigen::Index>(I.joints.size()));
  for (std::size_t i = 0; i < I.joints.size(); ++i) {
    const double link = I.true_angle(static_cast<int>(i));
    // The encoder sits on the motor side of the gear play.
    double r = play > 0 ? I.joints[i].motor : link;
    const auto& offsets = I.build_truth.joint_zero_offsets_rad;
    if (I.build_truth.has_errors && i < offsets.size()) r += offsets[i];
    if (N.encoder_noise_deg > 0) r += N.encoder_noise_deg * kDeg * n(I.sensor_rng);
    if (N.encoder_resolution_deg > 0) {
      const double res = N.encoder_resolution_deg * kDeg;
      r = std::round(r / res) * res;
    }
    q[static_cast<Eigen::Index>(i)] = r;
  }
  return q;
}

double SimWorld::wheel_speed() const {
  const double w = dJointGetHingeAngleRate(impl_->wheel_joint);
  const double s = impl_->opt.noise.wheel_speed_noise_rad_s;
  if (s <= 0) return w;
  std::normal_distribution<double> n(0, s);
  return w + n(impl_->sensor_rng);
}

std::optional<CameraFrame> SimWorld::camera_frame() {
  auto& I = *impl_;
  const double t = I.now() + 1e-9;
  std::optional<Impl::PendingFrame> best;
  while (!I.pending.empty() && I.pending.front().stamp + I.opt.noise.camera_latency_s <= t) {
    if (!I.pending.front().dropped) best = std::move(I.pending.front());
    I.pending.pop_front();
  }
  if (!best) return std::nullopt;
  CameraFrame f;
  f.stamp_s = best->stamp;
  f.sequence = best->sequence;
  f.image = I.camera->capture(best->scene, best->gain);
  return f;
}

CameraIntrinsics SimWorld::camera_intrinsics() const {
  CameraIntrinsics c;
  const auto& k = impl_->nominal_k;
  c.width_px = impl_->opt.camera.width_px;
  c.height_px = impl_->opt.camera.height_px;
  c.fx = k.fx;
  c.fy = k.fy;
  c.cx = k.cx;
  c.cy = k.cy;
  c.distortion = impl_->opt.camera.distortion;
  return c;
}

CameraIntrinsics SimWorld::true_camera_intrinsics() const {
  CameraIntrinsics c = camera_intrinsics();
  const PinholeModel k = pinhole(impl_->true_camera);
  c.distortion = impl_->true_camera.distortion;
  c.fx = k.fx;
  c.fy = k.fy;
  c.cx = k.cx;
  c.cy = k.cy;
  return c;
}

Scene SimWorld::scene() const { return impl_->scene(); }

BuildTruth SimWorld::build_truth() const { return impl_->build_truth; }

cv::Mat SimWorld::render_camera_ideal() const {
  return impl_->camera->render_ideal(impl_->scene());
}

}  // namespace dock6d::world::sim
