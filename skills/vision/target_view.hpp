// What the arm camera says about the target in one frame, and the
// `target_in_view` decision of Algorithm 1 (lines 15-18: re-search when the
// rig drifts during manipulation): the marker is centred within delta_px
// (E <= delta) and, when asked for, the target's tag is seen.
//
// Easiest path (one TargetViewer per skill or node, not shared by threads):
//   TargetViewer viewer(tag_options, robot.camera_intrinsics());
//   if (auto frame = robot.camera_frame()) {
//     TargetView v = viewer.observe(frame->image);
//     bool ok = target_in_view(v, {.delta_px = 12});
//   }
#pragma once

#include <optional>
#include <string>

#include "skills/vision/blob_tracker.hpp"
#include "skills/vision/tag_detector.hpp"

namespace dock6d::skills::vision {

struct TargetView {
  BlobObservation blob;
  std::optional<TagDetection> tag;  // the expected tag, if seen
  std::string tag_why_not;          // why not, when !tag
};

struct TargetInViewOptions {
  double delta_px = 12;     // centred when E (blob offset along the error axis) <= delta_px
  bool require_tag = true;  // also require the expected tag to be seen
};

// E <= delta (false when the marker is not seen: E is +infinity) and, if
// required, the tag seen. `why_not` (if given) says which part failed.
bool target_in_view(const TargetView& view, const TargetInViewOptions& options = {},
                    std::string* why_not = nullptr);

// The blob tracker and the tag detector run on the same frame. The blob
// offsets are measured from the principal point (cx, cy): centred means on
// the optical axis.
class TargetViewer {
 public:
  TargetViewer(const TagDetectorOptions& tag_options, const world::CameraIntrinsics& intrinsics,
               const BlobTrackerOptions& blob_options = {});
  // Runs both on a CV_8UC3 BGR frame.
  TargetView observe(const cv::Mat& bgr);
  // Only the blob (cheap; for the search and centring loops).
  BlobObservation observe_blob(const cv::Mat& bgr);

  BlobTracker& blob_tracker() { return blob_; }
  TagDetector& tag_detector() { return tag_; }

 private:
  BlobTracker blob_;
  TagDetector tag_;
  cv::Point2d principal_point_;
};

}  // namespace dock6d::skills::vision
