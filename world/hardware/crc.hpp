// The two checksums of the hardware buses: CRC-16/CCITT-FALSE for dock6d's
// module bus (PROTOCOL.md) and the CRC-16 of Dynamixel Protocol 2.0
// (polynomial 0x8005, initial value 0, not reflected; ROBOTIS e-Manual).
#pragma once

#include <cstdint>
#include <span>

namespace dock6d::world::hardware {

// CRC-16/CCITT-FALSE: polynomial 0x1021, initial 0xFFFF, not reflected, no
// final XOR ("123456789" -> 0x29B1).
std::uint16_t crc16_ccitt(std::span<const std::uint8_t> bytes);

// Dynamixel Protocol 2.0's CRC-16 (CRC-16/UMTS: polynomial 0x8005, initial
// 0, not reflected; "123456789" -> 0xFEE8). `crc` continues a running value.
std::uint16_t crc16_dynamixel(std::span<const std::uint8_t> bytes, std::uint16_t crc = 0);

}  // namespace dock6d::world::hardware
