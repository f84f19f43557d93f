// Private to world/sim: the state of one SimWorld and the helpers its parts
// share. The implementation is split by concern, one file each:
//
//   sim_bodies.cpp     building the ODE world: rig, wheel, arm, joints, start pose
//   sim_target.cpp     target C (and its wedge) on the table
//   sim_step.cpp       one physics step: wheel, pivot friction, arm servos, contacts
//   sim_dock.cpp       contacts, the capture envelope and the latch
//   sim_aggregate.cpp  taking the latched module into the arm; pivot inertia and momentum
//   sim_sensors.cpp    encoders, wheel speed, camera frames, the scene
//   sim_world.cpp      SimWorld's own surface: checks, commands, ground truth
//
// Determinism rests on order: ODE objects are created, and the seeded
// generators drawn from, in the order build() gives; one step does its work
// in the order step() gives.
#pragma once

#include <cmath>
#include <cstdint>
#include <deque>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "world/ground_truth.hpp"
#include "world/sim/camera_renderer.hpp"
#include "world/sim/ode_handles.hpp"
#include "world/sim/sim_world.hpp"

namespace dock6d::world::sim {
namespace detail {

using Iso = Eigen::Isometry3d;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

inline constexpr double kDeg = M_PI / 180.0;

inline Iso rot_z(double a) {
  Iso p = Iso::Identity();
  p.linear() = Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix();
  return p;
}

inline Iso translation(const Vec3& t) {
  Iso p = Iso::Identity();
  p.translation() = t;
  return p;
}

inline double wrap_pi(double a) { return std::remainder(a, 2 * M_PI); }

inline std::uint64_t splitmix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Pose from a position and roll-pitch-yaw in degrees (z-y-x).
Iso rpy_pose(const Vec3& xyz, const Vec3& rpy_deg);
Mat3 box_inertia(double m, const Vec3& size);
Iso body_pose(dBodyID b);
// A rotation in ODE's 3x4 layout; round-off entries become exact zeros.
void to_ode(const Mat3& m, dMatrix3 r);

// A small rigid error (build errors): rotation vector and translation
// Gaussian per axis with sigma = size / sqrt(3). Always six draws, whatever
// the sizes, so that one build seed keeps the other terms' errors when a
// size changes.
Iso draw_pose_error(std::mt19937_64& rng, double rot_deg, double trans_m);

// A mass element rigidly attached to a body being built.
struct MassPart {
  Iso frame;  // in the table frame
  double mass = 0;
  Vec3 com;      // in `frame`
  Mat3 inertia;  // about com, `frame` axes
};
MassPart link_mass(const model::LinkSpec& link, const Iso& frame);
// Creates a body at the common centre of mass of `parts`, axes aligned with
// the table frame.
dBodyID make_body(dWorldID world, const std::vector<MassPart>& parts);

}  // namespace detail

struct SimWorld::Impl {
  using Iso = detail::Iso;
  using Vec3 = detail::Vec3;

  // kWaiting: a target of a several-target world that is not the current
  // one (it rests on the table until the end dock comes to it).
  enum class Kind { kTable, kWedge, kArm, kTarget, kWaiting };
  struct GeomInfo {
    Kind kind;
    int link;  // index into arm_links or target_links
  };
  struct LinkRef {
    int body = 0;  // index into bodies
    Iso link_in_body = Iso::Identity();
    model::LinkSpec spec;
    dGeomID geom = nullptr;
  };
  struct ServoJoint {
    dJointID joint = nullptr;
    model::JointSpec spec;
    double setpoint = 0;  // ramped towards target
    double motor = 0;     // motor-side shaft angle (differs from the link's only with gear play)
    double target = 0;
    double speed = 0;         // commanded ramp speed
    double torque_scale = 1;  // the share of max_torque_nm the servo has (a limp joint: < 1)
  };
  struct PendingFrame {
    Scene scene;
    double stamp = 0;
    std::uint64_t sequence = 0;
    bool dropped = false;
    double gain = 1;
  };
  // The set-up draws of one build, in the order they are taken (the normal
  // distribution keeps its spare value between draws).
  struct SetupDraws {
    std::mt19937_64 rng;
    std::normal_distribution<double> normal{0, 1};
    std::uniform_real_distribution<double> uniform{0, 1};
  };
  // The arm at rig angle 0 and joint angles 0, as build() lays it out.
  struct ArmLayout {
    std::vector<double> q0;                  // joint angles, chain order
    std::vector<Iso> link_world;             // every link, chain order
    std::vector<model::LinkSpec> all_links;  // the same links' specs
    std::vector<std::vector<int>> segments;  // link indices a body; [0] rides on the rig
  };

  OdeLibrary ode;  // first member: ODE closes last
  WorldOptions opt;
  WorldHandle world;
  SpaceHandle space;
  JointGroupHandle contact_group;
  dGeomID table_geom = nullptr;
  dGeomID wedge_geom = nullptr;
  std::vector<Vec3> wedge_vertices;
  Vec3 resting_normal = Vec3::UnitZ();

  std::vector<dBodyID> bodies;  // 0: rig, 1: wheel, then arm segments, then target
  dJointID pivot = nullptr;
  dJointID wheel_joint = nullptr;
  std::vector<LinkRef> arm_links;     // every link of every arm module, chain order
  std::vector<ServoJoint> joints;     // chain order
  std::vector<LinkRef> target_links;  // the current target module's links
  int target_body = -1;               // while the target is one rigid body
  int target_tag_id = 0;              // the current target's tag
  bool target_on_wedge = false;       // the current target stands on the wedge
  // A several-target world (WorldOptions::more_targets): the targets not yet
  // current, one rigid body each, and the modules aggregated before the
  // current target (part of the arm; their latches hold them on).
  struct WaitingTarget {
    std::vector<LinkRef> links;
    int body = -1;
    int tag_id = 0;
    bool on_wedge = false;
    Vec3 resting_normal = Vec3::UnitZ();
  };
  std::vector<WaitingTarget> waiting;
  std::vector<LinkRef> carried_links;  // modules in chain order, links in module order
  std::vector<dJointID> carried_latches;
  // GeomInfo::link of a carried link: kCarriedLink + its index in carried_links.
  static constexpr int kCarriedLink = 1000;
  int contact_end_link = 0;         // GeomInfo::link of the end dock's link (end_link or carried)
  std::deque<GeomInfo> geom_infos;  // stable addresses for dGeomSetData
  int end_link = 0;                 // the original end link (the camera is on it)
  Iso rig_parts[2];                 // bar and module A boxes in the rig body frame
  model::Chain chain;               // the nominal chain (what the robot reports)

  // The drawn build (draw_build()): the physical robot's true mount,
  // connections, encoder offsets and intrinsics. Nominal when the noise
  // profile has no build errors.
  BuildTruth build_truth;
  Iso true_camera_mount = Iso::Identity();
  std::vector<Iso> true_connections;  // per arm module, as chain.connections
  CameraOptions true_camera;          // rendered through
  std::mt19937_64 build_rng;          // goes on drawing at each latch

  std::uint64_t steps = 0;
  double rig_angle = 0;  // unwrapped
  double last_pivot_angle = 0;
  double wheel_command = 0;
  double friction_scale = 1;
  double ripple_amp = 0;
  double ripple_a[6] = {0}, ripple_phase[6] = {0};

  dJointID latch_joint = nullptr;
  bool aggregated = false;
  std::string dock_message;
  std::uint64_t last_end_contact_step = 0, last_dock_contact_step = 0;
  bool any_end_contact = false, any_dock_contact = false;
  bool target_touches_support = true;
  bool target_touches_table = false;
  double latch_turn = 0;

  std::unique_ptr<CameraSensor> camera;
  PinholeModel nominal_k;
  double next_capture = 0;
  std::uint64_t frame_sequence = 0;
  std::deque<PendingFrame> pending;

  std::mt19937_64 sensor_rng;  // mutable readings: encoder, wheel
  std::mt19937_64 frame_rng;   // drops and exposure
  Vec3 push_force = Vec3::Zero(), push_point = Vec3::Zero();
  bool push_pending = false;
  double rig_torque_nm = 0;  // push_rig(): about the pivot axis, for one step
  bool rig_torque_pending = false;

  explicit Impl(const WorldOptions& o) : opt(o) {}

  double step_s() const { return opt.physics.step_s; }
  double now() const { return static_cast<double>(steps) * step_s(); }

  // --- building (sim_bodies.cpp) ---
  void build();
  void create_ode_world();
  void draw_table_and_friction(SetupDraws& draws);
  ArmLayout lay_out_arm() const;
  dBodyID build_rig(const ArmLayout& arm);
  dBodyID build_wheel();
  void build_arm_segments(const ArmLayout& arm);
  void build_pivot_and_wheel_joints(dBodyID rig, dBodyID wheel);
  void build_arm_joints(const ArmLayout& arm);
  void move_to_start_configuration();
  void build_camera(SetupDraws& draws);
  // Draws the build errors from their own generator (seeded by build_seed).
  void draw_build();
  // Module m's dock A in module m-1's dock B as physically built.
  Iso connection(std::size_t m) const {
    return m < true_connections.size() ? true_connections[m] : chain.connections[m];
  }
  Iso base_frame(double rig_angle_rad) const;
  Iso wheel_frame() const;
  // Link frames of one module from its dock A frame at joint angles q (null:
  // all zero); dock_b (optional) receives the module's dock B frame.
  static std::vector<Iso> module_link_frames(const model::ModuleSpec& m, const Iso& dock_a,
                                             const double* q, Iso* dock_b);
  dGeomID add_box_geom(dBodyID body, const model::LinkSpec& link, const Iso& link_world, Kind kind,
                       int index);
  // Moves the rig and arm bodies (at rest) to rig angle `a` and joint angles `q`.
  void place(double a, const std::vector<double>& q);
  dJointID make_servo(dBodyID child, dBodyID parent, const Vec3& anchor, const Vec3& axis,
                      const model::JointSpec& spec);

  // --- the target (sim_target.cpp) ---
  void build_target(std::mt19937_64& rng);
  // One target body at `placement` (on the table) into `links`; returns its body index.
  int build_target_body(const TargetPlacement& placement, std::mt19937_64& rng, Kind kind,
                        std::vector<LinkRef>& links);
  // Makes waiting target i the current one (the current one waits in its place).
  void swap_current_target(std::size_t i);
  // After an aggregation in a several-target world: the aggregated module
  // is carried, the first waiting target becomes current.
  void carry_aggregated_module();
  static void set_geom_kind(const LinkRef& l, Kind kind, int link);
  Iso build_wedge();  // returns the slope frame the target rests on
  Iso link_pose(const LinkRef& l) const;
  Iso target_dock() const;
  double target_lowest_z() const;

  // --- stepping (sim_step.cpp) ---
  void step();
  void apply_push();
  void apply_rig_torque();
  void servo(ServoJoint& j, double dt, double play);
  double friction_at(double angle, double base) const;

  // --- contacts and latch (sim_dock.cpp) ---
  static void near_callback(void* data, dGeomID a, dGeomID b);
  void collide(dGeomID a, dGeomID b);
  // The dock envelope test: "" when inside, otherwise why not.
  std::string envelope_violation(double* turn) const;
  bool recent(std::uint64_t step_mark) const;
  void latch(bool on);
  void attach_latch(dBodyID target);
  // The body whose dock is the free end dock (the arm's end link, or the
  // last carried module's).
  dBodyID end_body() const;

  // --- aggregation and pivot totals (sim_aggregate.cpp) ---
  bool aggregate(std::string* why_not);
  void split_target_into_links(const std::vector<Iso>& frames, const Vec3& v, const Vec3& w,
                               const Vec3& c);
  bool on_rig(dBodyID b) const;  // the target counts only while latched
  double inertia_about_pivot() const;
  double angular_momentum_about_pivot() const;

  // --- sensors (sim_sensors.cpp) ---
  // The arm's own end dock (where the camera is mounted and the latch is).
  Iso arm_end_dock() const;
  // The end dock of the chain as it is now: after aggregation the target
  // module's free dock B.
  Iso end_dock() const;
  // The camera stays physically on the arm's original end module.
  Iso camera_pose() const;
  void capture_if_due();
  Scene scene() const;
  double true_angle(int i) const;
};

}  // namespace dock6d::world::sim
