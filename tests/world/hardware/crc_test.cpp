// The two bus checksums against their catalogue check values and the
// Dynamixel e-Manual's worked example.
#include "world/hardware/crc.hpp"

#include <gtest/gtest.h>

#include <string_view>
#include <vector>

namespace dock6d::world::hardware {
namespace {

std::vector<std::uint8_t> ascii(std::string_view s) { return {s.begin(), s.end()}; }

TEST(Crc, CcittFalseCheckValue) { EXPECT_EQ(crc16_ccitt(ascii("123456789")), 0x29B1); }

TEST(Crc, DynamixelCheckValue) { EXPECT_EQ(crc16_dynamixel(ascii("123456789")), 0xFEE8); }

TEST(Crc, DynamixelPingExampleOfTheSpecification) {
  // e-Manual, Protocol 2.0, Ping example: FF FF FD 00 01 03 00 01 | 19 4E.
  const std::vector<std::uint8_t> ping = {0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x03, 0x00, 0x01};
  EXPECT_EQ(crc16_dynamixel(ping), 0x4E19);
}

TEST(Crc, DynamixelContinuesARunningValue) {
  const auto all = ascii("123456789");
  const std::uint16_t head = crc16_dynamixel(std::span(all).first(4));
  EXPECT_EQ(crc16_dynamixel(std::span(all).subspan(4), head), 0xFEE8);
}

}  // namespace
}  // namespace dock6d::world::hardware
