// dock6d's module bus: the frames and messages between the host (the
// HardwareRobot) and the modules (or the emulator that plays them), as
// world/hardware/PROTOCOL.md specifies them byte for byte.
//
// Easiest path: `encode_message(module, sequence, message)` gives the bytes
// of one frame; a `FrameReader` is fed whatever the transport read and calls
// back once per valid message. Bad frames (checksum, oversized, short
// payload, unknown type, out-of-order sequence) are counted in
// `FrameReader::counters()` and dropped; the reader never throws on input.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <variant>
#include <vector>

namespace dock6d::world::hardware::bus {

inline constexpr std::uint8_t kStartByte = 0xA5;
inline constexpr std::uint8_t kProtocolMajor = 1;  // a different major is refused
inline constexpr std::uint8_t kProtocolMinor = 0;
inline constexpr std::size_t kHeaderBytes = 7;  // start, length (2), type, module, sequence (2)
inline constexpr std::size_t kCrcBytes = 2;
inline constexpr std::size_t kMaxPayloadBytes = 512;
inline constexpr std::size_t kMaxJointsPerModule = 8;
inline constexpr std::size_t kMaxReasonBytes = 200;
inline constexpr std::uint8_t kHostId = 0x00;
inline constexpr std::uint8_t kBroadcastId = 0xFF;

enum class MessageType : std::uint8_t {
  kHello = 0x01,           // host -> broadcast: version handshake
  kHelloReply = 0x02,      // bus -> host
  kHeartbeat = 0x03,       // either way: liveness, echoed
  kHeartbeatReply = 0x04,  // the echo
  kJointTargets = 0x10,    // host -> module
  kWheelSpeed = 0x11,      // host -> wheel module
  kLatch = 0x12,           // host -> module: latch or release a dock
  kAggregate = 0x13,       // host -> module: the module held by a dock joins the arm
  kDiscover = 0x14,        // host -> broadcast: send the topology
  kModuleState = 0x20,     // module -> host: encoders and dock status
  kWheelState = 0x21,      // wheel module -> host
  kLatchResult = 0x22,     // module -> host: outcome of a latch command
  kTopology = 0x23,        // bus -> host: who is docked to which dock of whom
};

struct Hello {
  std::uint8_t major = kProtocolMajor;
  std::uint8_t minor = kProtocolMinor;
};
struct HelloReply {
  std::uint8_t major = kProtocolMajor;
  std::uint8_t minor = kProtocolMinor;
  bool accepted = true;  // false: the bus refuses the host's major version
};
struct Heartbeat {
  std::uint32_t token = 0;
  std::uint32_t sender_time_ms = 0;
};
struct HeartbeatReply {
  std::uint32_t token = 0;  // the heartbeat's token
  std::uint32_t sender_time_ms = 0;
};
struct JointTarget {
  double position_rad = 0;  // on the wire: int32 microradians
  double speed_rad_s = 0;   // on the wire: uint16 milliradians per second
};
struct JointTargets {
  std::vector<JointTarget> joints;  // the module's joints in order, at most kMaxJointsPerModule
};
struct WheelSpeed {
  double speed_rad_s = 0;  // int32 mrad/s
};
struct Latch {
  std::uint8_t dock = 1;  // 0: dock A, 1: dock B
  bool latch = true;      // false: release
};
struct Aggregate {
  std::uint8_t dock = 1;
};
struct Discover {};
struct DockState {
  bool latched = false;
  bool contact = false;
};
struct ModuleState {
  std::uint32_t time_ms = 0;  // module clock
  std::vector<double> joint_rad;
  DockState dock_a, dock_b;
};
struct WheelState {
  std::uint32_t time_ms = 0;
  double speed_rad_s = 0;
};
struct LatchResult {
  std::uint8_t dock = 1;
  bool latched = false;
  std::string reason;  // why not, when it failed (at most kMaxReasonBytes)
};
enum class ModuleKind : std::uint8_t { kWheel = 0, kArm = 1, kHeld = 2 };
// One module on the bus and where it hangs: its dock A is mated to
// `parent`'s dock `parent_dock` (parent kHostId: the arm base or the rig).
struct Link {
  std::uint8_t module = 0;
  ModuleKind kind = ModuleKind::kArm;
  std::uint8_t joints = 0;
  std::uint8_t dock = 0;  // the module's dock that is mated (0: A, 1: B)
  std::uint8_t parent = kHostId;
  std::uint8_t parent_dock = 1;
};
struct Topology {
  std::vector<Link> links;  // at most 32
};

using Message =
    std::variant<Hello, HelloReply, Heartbeat, HeartbeatReply, JointTargets, WheelSpeed, Latch,
                 Aggregate, Discover, ModuleState, WheelState, LatchResult, Topology>;

MessageType type_of(const Message& m);
const char* type_name(MessageType t);

struct Frame {
  MessageType type = MessageType::kHeartbeat;
  std::uint8_t module = 0;  // host -> bus: destination; bus -> host: source
  std::uint16_t sequence = 0;
  std::vector<std::uint8_t> payload;
};

// The payload of a message (little-endian, PROTOCOL.md's tables).
std::vector<std::uint8_t> encode_payload(const Message& m);
// The frame's bytes: start byte, header, payload, CRC-16/CCITT-FALSE.
std::vector<std::uint8_t> encode_frame(const Frame& f);
std::vector<std::uint8_t> encode_message(std::uint8_t module, std::uint16_t sequence,
                                         const Message& m);

enum class PayloadError { kNone, kShort, kLong, kUnknownType, kBadValue };
// Decodes a frame's payload by its type; nullopt with the error (and a
// reason in *why) when it does not fit.
std::optional<Message> decode_payload(const Frame& f, PayloadError* error = nullptr,
                                      std::string* why = nullptr);

struct ReaderCounters {
  std::uint64_t messages = 0;       // accepted
  std::uint64_t bad_crc = 0;        // checksum mismatch
  std::uint64_t oversized = 0;      // length field past kMaxPayloadBytes
  std::uint64_t short_payload = 0;  // payload shorter (or longer) than its type's layout
  std::uint64_t unknown_type = 0;
  std::uint64_t out_of_order = 0;   // sequence not after the sender's last
  std::uint64_t bad_value = 0;      // a field out of its range (e.g. too many joints)
  std::uint64_t skipped_bytes = 0;  // bytes between frames (noise, resynchronisation)
  std::uint64_t bad_frames() const {
    return bad_crc + oversized + short_payload + unknown_type + out_of_order + bad_value;
  }
};

// A stream decoder: feed it bytes as they come, in pieces of any size. It
// keeps at most one frame's worth of bytes. A sender's sequence must move
// forward (modulo 2^16, less than half the circle); Hello and HelloReply
// restart it.
class FrameReader {
 public:
  using OnMessage = std::function<void(const Frame&, const Message&)>;
  void feed(std::span<const std::uint8_t> bytes, const OnMessage& on_message);
  const ReaderCounters& counters() const { return counters_; }
  // Forgets every sender's sequence and any partial frame (after a reconnect).
  void reset();

 private:
  bool accept_sequence(const Frame& f);
  std::vector<std::uint8_t> buffer_;
  std::optional<std::uint16_t> last_sequence_[256];
  ReaderCounters counters_;
};

}  // namespace dock6d::world::hardware::bus
