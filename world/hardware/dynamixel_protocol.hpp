// Dynamixel Protocol 2.0 (ROBOTIS e-Manual, "DYNAMIXEL Protocol 2.0"),
// written from its public specification: packet framing with byte
// stuffing, the instruction set, CRC-16 (world/hardware/crc.hpp), sync read
// and sync write; and the X-series control table entries position control
// needs.
//
// Packet: FF FF FD 00 | ID | LEN_L LEN_H | INST | PARAM... | CRC_L CRC_H,
// LEN = stuffed parameter bytes + 3 (the instruction and the CRC). Any
// FF FF FD in INST..PARAM gets an extra FD after it on the wire; the CRC
// covers the stuffed bytes from the header on. A status packet is INST 0x55
// with the error byte first among the parameters (`Packet::error` here).
//
// Easiest path: `encode_packet(sync_write(...))` to send, a `PacketReader`
// to receive (bad packets counted and dropped, never thrown).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <vector>

namespace dock6d::world::hardware::dxl {

inline constexpr std::uint8_t kBroadcastId = 0xFE;
inline constexpr std::uint8_t kMaxId = 0xFC;     // 0..252 address servos
inline constexpr std::size_t kMaxLength = 1024;  // largest LEN accepted
inline constexpr std::size_t kHeaderBytes = 7;   // FF FF FD 00 ID LEN_L LEN_H

enum class Instruction : std::uint8_t {
  kPing = 0x01,
  kRead = 0x02,
  kWrite = 0x03,
  kRegWrite = 0x04,
  kAction = 0x05,
  kFactoryReset = 0x06,
  kReboot = 0x08,
  kClear = 0x10,
  kStatus = 0x55,
  kSyncRead = 0x82,
  kSyncWrite = 0x83,
  kBulkRead = 0x92,
  kBulkWrite = 0x93,
};
bool is_instruction(std::uint8_t byte);

struct Packet {
  std::uint8_t id = 1;
  Instruction instruction = Instruction::kPing;
  std::uint8_t error = 0;            // status packets only (0: no error)
  std::vector<std::uint8_t> params;  // unstuffed; for a status packet, after the error byte
  bool operator==(const Packet&) const = default;
};

// The packet's bytes on the wire (stuffed, LEN and CRC filled in).
std::vector<std::uint8_t> encode_packet(const Packet& p);

// Instruction packets (addresses and lengths little-endian, as the spec has them).
Packet ping(std::uint8_t id);
Packet read(std::uint8_t id, std::uint16_t address, std::uint16_t length);
Packet write(std::uint8_t id, std::uint16_t address, std::span<const std::uint8_t> data);
Packet sync_read(std::uint16_t address, std::uint16_t length, std::span<const std::uint8_t> ids);
struct SyncWriteItem {
  std::uint8_t id = 1;
  std::vector<std::uint8_t> data;  // `length` bytes
};
Packet sync_write(std::uint16_t address, std::uint16_t length,
                  const std::vector<SyncWriteItem>& items);
Packet status(std::uint8_t id, std::uint8_t error, std::vector<std::uint8_t> params);

// Parsed instruction parameters (what a servo, or the emulator, needs);
// nullopt when the parameters do not fit the instruction's layout.
struct ReadRequest {
  std::uint16_t address = 0, length = 0;
};
struct WriteRequest {
  std::uint16_t address = 0;
  std::vector<std::uint8_t> data;
};
struct SyncReadRequest {
  std::uint16_t address = 0, length = 0;
  std::vector<std::uint8_t> ids;
};
struct SyncWriteRequest {
  std::uint16_t address = 0, length = 0;
  std::vector<SyncWriteItem> items;
};
std::optional<ReadRequest> parse_read(const Packet& p);
std::optional<WriteRequest> parse_write(const Packet& p);
std::optional<SyncReadRequest> parse_sync_read(const Packet& p);
std::optional<SyncWriteRequest> parse_sync_write(const Packet& p);

// Little-endian helpers for control-table values.
std::vector<std::uint8_t> le_bytes(std::uint32_t value, int count);
std::uint32_t le_value(std::span<const std::uint8_t> bytes);

struct ReaderCounters {
  std::uint64_t packets = 0;
  std::uint64_t bad_crc = 0;
  std::uint64_t oversized = 0;     // LEN past kMaxLength
  std::uint64_t short_packet = 0;  // LEN too small for its instruction (or a status without error)
  std::uint64_t unknown_instruction = 0;
  std::uint64_t bad_stuffing = 0;  // FF FF FD not followed by FD inside the packet
  std::uint64_t skipped_bytes = 0;
  std::uint64_t bad_packets() const {
    return bad_crc + oversized + short_packet + unknown_instruction + bad_stuffing;
  }
};

// A stream decoder for packets in either direction; feed it bytes in pieces
// of any size.
class PacketReader {
 public:
  using OnPacket = std::function<void(const Packet&)>;
  void feed(std::span<const std::uint8_t> bytes, const OnPacket& on_packet);
  const ReaderCounters& counters() const { return counters_; }
  void reset() { buffer_.clear(); }

 private:
  std::vector<std::uint8_t> buffer_;
  ReaderCounters counters_;
};

// The X series (XM430, XL430, XC430, XM540, ...) control table, the entries
// position control uses. Units: position 4096 pulses a turn; profile
// velocity 0.229 rpm a unit; Moving 1 while the profile runs.
namespace xseries {
inline constexpr std::uint16_t kOperatingMode = 11;     // 1 byte; 3: position, 4: extended position
inline constexpr std::uint16_t kTorqueEnable = 64;      // 1 byte
inline constexpr std::uint16_t kProfileVelocity = 112;  // 4 bytes
inline constexpr std::uint16_t kGoalPosition = 116;     // 4 bytes
inline constexpr std::uint16_t kMoving = 122;           // 1 byte
inline constexpr std::uint16_t kPresentPosition = 132;  // 4 bytes
// Sync write of profile velocity and goal position in one (112..119).
inline constexpr std::uint16_t kCommandAddress = kProfileVelocity;
inline constexpr std::uint16_t kCommandLength = 8;
// Sync read from Moving to the end of Present Position (122..135).
inline constexpr std::uint16_t kFeedbackAddress = kMoving;
inline constexpr std::uint16_t kFeedbackLength = 14;
inline constexpr double kPulsesPerTurn = 4096;
inline constexpr double kRpmPerVelocityUnit = 0.229;
inline constexpr std::uint32_t kCentrePosition = 2048;
}  // namespace xseries

}  // namespace dock6d::world::hardware::dxl
