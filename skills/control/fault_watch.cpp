// Camera and wheel watches; see fault_watch.hpp.
#include "skills/control/fault_watch.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace dock6d::skills::control {

void CameraWatch::step(double t_s, bool fresh) {
  if (fresh || last_frame_s_ < 0) last_frame_s_ = t_s;
  silent_for_s_ = t_s - last_frame_s_;
}

void WheelWatch::step(double t_s, double commanded_rad_s, double measured_rad_s) {
  if (faulty_) return;
  commanded_ = std::max(0.0, commanded_rad_s);  // one direction only
  if (max_speed_rad_s_ > 0) commanded_ = std::min(commanded_, max_speed_rad_s_);
  measured_ = measured_rad_s;
  if (std::abs(measured_ - commanded_) <= o_.tolerance_rad_s) {
    off_since_s_ = -1;
    return;
  }
  if (off_since_s_ < 0) off_since_s_ = t_s;
  off_for_s_ = t_s - off_since_s_;
  if (off_for_s_ >= o_.lag_s) faulty_ = true;
}

std::string WheelWatch::why() const {
  return fmt::format(
      "the wheel reads {:.1f} rad/s against {:.1f} rad/s commanded, {:.1f} s after it was off "
      "by more than {} rad/s (stuck, saturated or not answering)",
      measured_, commanded_, off_for_s_, o_.tolerance_rad_s);
}

}  // namespace dock6d::skills::control
