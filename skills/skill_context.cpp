// The skills' shared context and camera pipeline; see skill_context.hpp.
#include "skills/skill_context.hpp"

namespace dock6d::skills {
namespace {

vision::TagDetectorOptions tag_options(const TargetModuleInfo& t) {
  vision::TagDetectorOptions o;
  o.tag_size_m = t.tag_size_m;
  o.expected_tag_id = t.tag_id;
  return o;
}

}  // namespace

Perception::Perception(world::Robot& robot, const TargetModuleInfo& target,
                       const vision::BlobTrackerOptions& blob_options)
    : robot_(robot),
      intrinsics_(robot.camera_intrinsics()),
      blob_tracker_(blob_options),
      tag_detector_(tag_options(target), intrinsics_),
      principal_point_(intrinsics_.cx, intrinsics_.cy) {}

void Perception::poll() {
  const double now = robot_.now();
  if (now == polled_at_s_) return;
  polled_at_s_ = now;
  std::optional<world::CameraFrame> frame = robot_.camera_frame();
  if (!frame || frame->image.empty()) return;
  image_ = frame->image;
  stamp_s_ = frame->stamp_s;
  ++sequence_;
  blob_ = blob_tracker_.track(image_, principal_point_);
}

const std::optional<vision::TagDetection>& Perception::tag() {
  if (tag_sequence_ != sequence_) {
    tag_sequence_ = sequence_;
    tag_.reset();
    tag_why_not_.clear();
    if (!image_.empty()) tag_ = tag_detector_.detect(image_, &tag_why_not_);
  }
  return tag_;
}

void Perception::set_tag_id(int tag_id) {
  vision::TagDetectorOptions o = tag_detector_.options();
  o.expected_tag_id = tag_id;
  tag_detector_ = vision::TagDetector(o, intrinsics_);
  tag_sequence_ = 0;
  tag_.reset();
  tag_why_not_.clear();
}

void SkillContext::bind(world::Robot& robot, const TargetModuleInfo& target,
                        const vision::BlobTrackerOptions& blob_options) {
  robot_ = &robot;
  target_ = target;
  perception_ = std::make_unique<Perception>(robot, target, blob_options);
  start_joints_ = robot.joint_positions();
}

}  // namespace dock6d::skills
