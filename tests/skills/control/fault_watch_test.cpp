// The camera and wheel watches: silent only after the pause, given up only
// after the bound, a frame resets them; a wheel that follows is never a
// fault, one that does not is one after lag_s and not before.
#include "skills/control/fault_watch.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace dock6d::skills::control {
namespace {

TEST(CameraWatch, SilentAfterThePauseGivenUpAfterTheBound) {
  CameraWatch w({.pause_after_s = 0.5, .give_up_after_s = 3.0});
  for (double t = 0; t < 2; t += 0.02) w.step(t, std::fmod(t, 0.066) < 0.02);  // 15 fps
  EXPECT_FALSE(w.silent());
  w.step(2.0, true);
  w.step(2.4, false);
  EXPECT_FALSE(w.silent());
  w.step(2.55, false);
  EXPECT_TRUE(w.silent());
  EXPECT_FALSE(w.given_up());
  w.step(4.95, false);
  EXPECT_FALSE(w.given_up());
  w.step(5.0, false);
  EXPECT_TRUE(w.given_up());
  EXPECT_NEAR(w.silent_for_s(), 3.0, 1e-12);
  w.step(5.02, true);  // a frame: not silent any more
  EXPECT_FALSE(w.silent());
}

TEST(CameraWatch, CountsFromItsFirstStep) {
  CameraWatch w({.pause_after_s = 0.5, .give_up_after_s = 3.0});
  w.step(100, false);
  w.step(100.4, false);
  EXPECT_FALSE(w.silent());
  w.step(100.6, false);
  EXPECT_TRUE(w.silent());
}

TEST(WheelWatch, AFollowingWheelIsNeverAFault) {
  WheelWatch w({.tolerance_rad_s = 2.0, .lag_s = 1.0}, 30);
  double wheel = 6;
  for (double t = 0; t < 20; t += 0.02) {
    // Jumps between 6 and 28 every 2 s; the motor needs 0.15 s to get there.
    const double command = std::fmod(t, 4) < 2 ? 28 : 6;
    wheel += std::clamp(command - wheel, -3.0, 3.0);
    w.step(t, command, wheel);
  }
  EXPECT_FALSE(w.faulty());
  // Commands past the wheel's limit are clamped as the robot clamps them.
  w.step(21, 40, 30);
  w.step(23, 40, 30);
  w.step(25, -5, 0);
  EXPECT_FALSE(w.faulty());
}

TEST(WheelWatch, AStuckWheelIsAFaultAfterLagSeconds) {
  WheelWatch w({.tolerance_rad_s = 2.0, .lag_s = 1.0});
  w.step(0, 6, 1.3);
  w.step(0.98, 6, 1.3);
  EXPECT_FALSE(w.faulty());
  w.step(0.99, 6, 5.0);  // it caught up: the clock starts again
  w.step(1.5, 8.5, 5.0);
  w.step(2.45, 8.5, 5.0);
  EXPECT_FALSE(w.faulty());
  w.step(2.5, 8.5, 5.0);
  EXPECT_TRUE(w.faulty());
  EXPECT_EQ(w.why(),
            "the wheel reads 5.0 rad/s against 8.5 rad/s commanded, 1.0 s after it was off by "
            "more than 2 rad/s (stuck, saturated or not answering)");
}

}  // namespace
}  // namespace dock6d::skills::control
