// Watches that tell a sensor or an actuator that has stopped answering from
// a world that is simply as it is, for the wheel-driven skills (search,
// center): a camera that sends no frames is not a marker out of view, and a
// wheel whose speed reading does not follow its commands is not a rig that
// is slow to turn. Each is stepped once a control tick with what the robot
// interface gives (frame arrivals, the commanded and the measured wheel
// speed); neither reads anything else.
//
// The failure codes they lead to are plain strings here, in one place, for
// the failure-code registry to take up.
#pragma once

#include <string>

namespace dock6d::skills::control {

// No camera frame came within CameraWatchOptions::give_up_after_s.
inline constexpr const char* kCameraSilent = "camera_silent";
// The wheel's speed reading did not follow its commands (stuck, saturated,
// or its driver not answering).
inline constexpr const char* kWheelFault = "wheel_fault";

struct CameraWatchOptions {
  // At 15 fps a frame comes every 67 ms; this long without one, the camera
  // is silent and the skill holds still rather than act on old news.
  double pause_after_s = 0.5;
  // This long without a frame, the skill gives up with camera_silent.
  double give_up_after_s = 20.0;
};

class CameraWatch {
 public:
  explicit CameraWatch(CameraWatchOptions options = {}) : o_(options) {}
  // Call once a tick: `fresh` is whether a new frame arrived since the last.
  void step(double t_s, bool fresh);
  // No frame for pause_after_s (hold still) / for give_up_after_s.
  bool silent() const { return silent_for_s_ >= o_.pause_after_s; }
  bool given_up() const { return silent_for_s_ >= o_.give_up_after_s; }
  double silent_for_s() const { return silent_for_s_; }
  const CameraWatchOptions& options() const { return o_; }

 private:
  CameraWatchOptions o_;
  double last_frame_s_ = -1;  // -1: not stepped yet (the watch starts at the first step)
  double silent_for_s_ = 0;
};

struct WheelWatchOptions {
  // The reading must come within this of the command...
  double tolerance_rad_s = 2.0;
  // ... within this long. The motor at its torque limit makes a full 0-30
  // rad/s jump in about 0.15 s; 2 s is also longer than the hardware file's
  // module timeout (1.5 s), so a bus that went silent is named module_dead
  // there before its stale wheel reading is taken for a wheel fault.
  double lag_s = 2.0;
};

class WheelWatch {
 public:
  // `max_speed_rad_s` clamps what is commanded as the robot does (0: no
  // clamp known).
  explicit WheelWatch(WheelWatchOptions options = {}, double max_speed_rad_s = 0)
      : o_(options), max_speed_rad_s_(max_speed_rad_s) {}
  // Call once a tick with the speed just commanded and the reading.
  void step(double t_s, double commanded_rad_s, double measured_rad_s);
  bool faulty() const { return faulty_; }
  // "the wheel reads 0.0 rad/s for 1.0 s against 6.0 commanded".
  std::string why() const;

 private:
  WheelWatchOptions o_;
  double max_speed_rad_s_;
  double off_since_s_ = -1;  // -1: following
  double commanded_ = 0, measured_ = 0, off_for_s_ = 0;
  bool faulty_ = false;
};

}  // namespace dock6d::skills::control
