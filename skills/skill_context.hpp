// What the skill nodes of one run share: the robot (the only window on the
// world a skill has), what is known about the target module from its data
// sheet (tag id and size, where its dock and marker sit relative to the tag),
// the camera pipeline (one blob tracker and tag detector for all nodes, run
// at most once per frame) and a little telemetry (the last blob error).
//
// A context can exist unbound (no robot): the node declarations (`dock6d
// nodes`, `validate`, `tree`) need no robot; ticking a skill node of an
// unbound context is a bug (std::logic_error).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>

#include "skills/vision/blob_tracker.hpp"
#include "skills/vision/tag_detector.hpp"
#include "world/robot.hpp"

namespace dock6d::skills {

// The target module as its data sheet describes it (no ground truth: where
// the tag and marker are printed on the module, not where the module is).
struct TargetModuleInfo {
  int tag_id = 0;
  double tag_size_m = 0.04;
  // The target's upward dock frame in its tag frame (AprilTag's frame).
  Eigen::Isometry3d dock_in_tag = Eigen::Isometry3d::Identity();
  // The marker square's centre in the target's dock frame, and its edge.
  Eigen::Vector3d marker_in_dock = Eigen::Vector3d::Zero();
  double marker_size_m = 0.024;
};

// The camera pipeline: polls the robot's camera once per tick time, tracks
// the blob on every new frame and detects the tag on demand (once a frame).
class Perception {
 public:
  Perception(world::Robot& robot, const TargetModuleInfo& target,
             const vision::BlobTrackerOptions& blob_options = {});
  // Takes the newest frame if one arrived (once per robot time step).
  void poll();
  // Sequence number of the newest frame processed (0: none yet).
  std::uint64_t frame_sequence() const { return sequence_; }
  double frame_stamp_s() const { return stamp_s_; }
  const vision::BlobObservation& blob() const { return blob_; }
  // The tag in the newest frame, detected at the first call for that frame.
  const std::optional<vision::TagDetection>& tag();
  const std::string& tag_why_not() const { return tag_why_not_; }
  // Looks for another tag from now on (a world of several targets, each
  // module with its own tag); the next tag() detects afresh.
  void set_tag_id(int tag_id);
  const world::CameraIntrinsics& intrinsics() const { return intrinsics_; }

 private:
  world::Robot& robot_;
  world::CameraIntrinsics intrinsics_;
  vision::BlobTracker blob_tracker_;
  vision::TagDetector tag_detector_;
  cv::Point2d principal_point_;
  cv::Mat image_;
  std::uint64_t sequence_ = 0;
  double stamp_s_ = -1;
  double polled_at_s_ = -1;
  vision::BlobObservation blob_;
  std::optional<vision::TagDetection> tag_;
  std::string tag_why_not_;
  std::uint64_t tag_sequence_ = 0;
};

class SkillContext {
 public:
  SkillContext() = default;
  // Binds the robot (and the target's data sheet). The robot must outlive
  // the context's use.
  void bind(world::Robot& robot, const TargetModuleInfo& target,
            const vision::BlobTrackerOptions& blob_options = {});
  bool bound() const { return robot_ != nullptr; }
  world::Robot& robot() const {
    if (!robot_) throw std::logic_error("skill node ticked without a robot (unbound SkillContext)");
    return *robot_;
  }
  Perception& perception() const {
    if (!perception_)
      throw std::logic_error("skill node ticked without a robot (unbound SkillContext)");
    return *perception_;
  }
  const TargetModuleInfo& target() const { return target_; }
  // Makes the module with this tag the target from now on (select_target):
  // the same data sheet, another tag id.
  void select_target(int tag_id) {
    target_.tag_id = tag_id;
    perception().set_tag_id(tag_id);
  }
  // The joints at the start of the run (the search pose), for `stow`.
  const Eigen::VectorXd& start_joints() const { return start_joints_; }
  // A grown arm's search pose (aggregate's search_pose_deg): where `stow`
  // returns to from now on.
  void set_start_joints(const Eigen::VectorXd& q) { start_joints_ = q; }
  // The last blob error E seen by a centring or search node (telemetry).
  double last_blob_error_px = std::numeric_limits<double>::infinity();

 private:
  world::Robot* robot_ = nullptr;
  TargetModuleInfo target_;
  std::unique_ptr<Perception> perception_;
  Eigen::VectorXd start_joints_;
};

}  // namespace dock6d::skills
