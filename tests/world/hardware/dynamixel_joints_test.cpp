// Joint <-> servo units through the hardware file's mapping (direction,
// zero, gear ratio) and the X series' units (4096 pulses a turn, 0.229 rpm
// a velocity unit).
#include "world/hardware/dynamixel_joints.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace dock6d::world::hardware {
namespace {

TEST(DynamixelUnits, StraightMappingIsTheXSeriesScale) {
  const ServoMapping m;
  EXPECT_EQ(servo_pulses(0, m), 2048);
  EXPECT_EQ(servo_pulses(M_PI / 2, m), 2048 + 1024);
  EXPECT_EQ(servo_pulses(-M_PI, m), 0);
  EXPECT_NEAR(joint_angle(3072, m), M_PI / 2, 1e-12);
  // 1 rad/s = 9.549 rpm = 41.7 units of 0.229 rpm.
  EXPECT_EQ(profile_velocity(1.0, m), 42u);
  EXPECT_EQ(profile_velocity(0.0, m), 1u);  // never 0, which would mean "no limit"
}

TEST(DynamixelUnits, DirectionZeroAndGearApplyBothWays) {
  const ServoMapping m{.id = 3, .direction = -1, .zero_rad = M_PI / 4, .gear_ratio = 2};
  // servo = -1 * 0.3 * 2 + pi/4
  const double servo_rad = -0.6 + M_PI / 4;
  EXPECT_EQ(servo_pulses(0.3, m), 2048 + std::lround(servo_rad / (2 * M_PI) * 4096));
  for (double q : {-1.2, -0.3, 0.0, 0.45, 1.5})
    EXPECT_NEAR(joint_angle(servo_pulses(q, m), m), q, 2 * M_PI / 4096 / 2 / 2 + 1e-12) << q;
  EXPECT_EQ(profile_velocity(1.0, m), 83u);  // the servo turns twice as fast: 83.4 units
}

}  // namespace
}  // namespace dock6d::world::hardware
