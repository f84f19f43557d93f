// Bitwise CRCs: the buses carry a few hundred bytes a tick, a table buys nothing.
#include "world/hardware/crc.hpp"

namespace dock6d::world::hardware {
namespace {

std::uint16_t crc16_msb_first(std::span<const std::uint8_t> bytes, std::uint16_t crc,
                              std::uint16_t polynomial) {
  for (const std::uint8_t b : bytes) {
    crc = static_cast<std::uint16_t>(crc ^ (static_cast<std::uint16_t>(b) << 8));
    for (int bit = 0; bit < 8; ++bit)
      crc = (crc & 0x8000) ? static_cast<std::uint16_t>((crc << 1) ^ polynomial)
                           : static_cast<std::uint16_t>(crc << 1);
  }
  return crc;
}

}  // namespace

std::uint16_t crc16_ccitt(std::span<const std::uint8_t> bytes) {
  return crc16_msb_first(bytes, 0xFFFF, 0x1021);
}

std::uint16_t crc16_dynamixel(std::span<const std::uint8_t> bytes, std::uint16_t crc) {
  return crc16_msb_first(bytes, crc, 0x8005);
}

}  // namespace dock6d::world::hardware
