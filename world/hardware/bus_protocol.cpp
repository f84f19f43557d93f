// The module bus codec; the layouts are PROTOCOL.md's tables.
#include "world/hardware/bus_protocol.hpp"

#include <algorithm>
#include <cmath>
#include <concepts>
#include <iterator>
#include <limits>

#include "world/hardware/crc.hpp"

namespace dock6d::world::hardware::bus {
namespace {

class Writer {
 public:
  void u8(std::uint8_t v) { out.push_back(v); }
  void u16(std::uint16_t v) {
    u8(static_cast<std::uint8_t>(v));
    u8(static_cast<std::uint8_t>(v >> 8));
  }
  void u32(std::uint32_t v) {
    u16(static_cast<std::uint16_t>(v));
    u16(static_cast<std::uint16_t>(v >> 16));
  }
  void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
  // A physical value as a rounded, saturated fixed-point integer.
  void fixed_i32(double v, double scale) {
    const double x = std::round(v * scale);
    constexpr double lo = std::numeric_limits<std::int32_t>::min();
    constexpr double hi = std::numeric_limits<std::int32_t>::max();
    i32(static_cast<std::int32_t>(std::isfinite(x) ? std::clamp(x, lo, hi) : 0.0));
  }
  void fixed_u16(double v, double scale) {
    const double x = std::round(v * scale);
    u16(static_cast<std::uint16_t>(std::isfinite(x) ? std::clamp(x, 0.0, 65535.0) : 0.0));
  }
  std::vector<std::uint8_t> out;
};

class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> b) : bytes_(b) {}
  bool u8(std::uint8_t& v) {
    if (at_ + 1 > bytes_.size()) return ok_ = false;
    v = bytes_[at_++];
    return true;
  }
  bool u16(std::uint16_t& v) {
    std::uint8_t lo = 0, hi = 0;
    if (!u8(lo) || !u8(hi)) return false;
    v = static_cast<std::uint16_t>(lo | (hi << 8));
    return true;
  }
  bool u32(std::uint32_t& v) {
    std::uint16_t lo = 0, hi = 0;
    if (!u16(lo) || !u16(hi)) return false;
    v = static_cast<std::uint32_t>(lo) | (static_cast<std::uint32_t>(hi) << 16);
    return true;
  }
  bool fixed_i32(double& v, double scale) {
    std::uint32_t u = 0;
    if (!u32(u)) return false;
    v = static_cast<double>(static_cast<std::int32_t>(u)) / scale;
    return true;
  }
  bool fixed_u16(double& v, double scale) {
    std::uint16_t u = 0;
    if (!u16(u)) return false;
    v = u / scale;
    return true;
  }
  bool flag(bool& v) {
    std::uint8_t b = 0;
    if (!u8(b)) return false;
    v = b != 0;
    return true;
  }
  bool ok() const { return ok_; }
  std::size_t remaining() const { return bytes_.size() - at_; }

 private:
  std::span<const std::uint8_t> bytes_;
  std::size_t at_ = 0;
  bool ok_ = true;
};

constexpr double kMicro = 1e6;
constexpr double kMilli = 1e3;

struct Encoder {
  Writer& w;
  void operator()(const Hello& m) {
    w.u8(m.major);
    w.u8(m.minor);
  }
  void operator()(const HelloReply& m) {
    w.u8(m.major);
    w.u8(m.minor);
    w.u8(m.accepted ? 1 : 0);
  }
  template <typename M>  // a heartbeat and its echo share one layout
  requires std::same_as<M, Heartbeat> || std::same_as<M, HeartbeatReply>
  void operator()(const M& m) {
    w.u32(m.token);
    w.u32(m.sender_time_ms);
  }
  void operator()(const JointTargets& m) {
    const std::size_t n = std::min(m.joints.size(), kMaxJointsPerModule);
    w.u8(static_cast<std::uint8_t>(n));
    for (std::size_t i = 0; i < n; ++i) {
      w.fixed_i32(m.joints[i].position_rad, kMicro);
      w.fixed_u16(m.joints[i].speed_rad_s, kMilli);
    }
  }
  void operator()(const WheelSpeed& m) { w.fixed_i32(m.speed_rad_s, kMilli); }
  void operator()(const Latch& m) {
    w.u8(m.dock);
    w.u8(m.latch ? 1 : 0);
  }
  void operator()(const Aggregate& m) { w.u8(m.dock); }
  void operator()(const Discover&) {}
  void operator()(const ModuleState& m) {
    w.u32(m.time_ms);
    const std::size_t n = std::min(m.joint_rad.size(), kMaxJointsPerModule);
    w.u8(static_cast<std::uint8_t>(n));
    for (std::size_t i = 0; i < n; ++i) w.fixed_i32(m.joint_rad[i], kMicro);
    w.u8(static_cast<std::uint8_t>((m.dock_a.latched ? 1 : 0) | (m.dock_a.contact ? 2 : 0) |
                                   (m.dock_b.latched ? 4 : 0) | (m.dock_b.contact ? 8 : 0)));
  }
  void operator()(const WheelState& m) {
    w.u32(m.time_ms);
    w.fixed_i32(m.speed_rad_s, kMilli);
  }
  void operator()(const LatchResult& m) {
    w.u8(m.dock);
    w.u8(m.latched ? 1 : 0);
    const std::size_t n = std::min(m.reason.size(), kMaxReasonBytes);
    w.u8(static_cast<std::uint8_t>(n));
    for (std::size_t i = 0; i < n; ++i) w.u8(static_cast<std::uint8_t>(m.reason[i]));
  }
  void operator()(const Topology& m) {
    const std::size_t n = std::min<std::size_t>(m.links.size(), 32);
    w.u8(static_cast<std::uint8_t>(n));
    for (std::size_t i = 0; i < n; ++i) {
      const Link& l = m.links[i];
      w.u8(l.module);
      w.u8(static_cast<std::uint8_t>(l.kind));
      w.u8(l.joints);
      w.u8(l.dock);
      w.u8(l.parent);
      w.u8(l.parent_dock);
    }
  }
};

struct Decoded {
  std::optional<Message> message;
  PayloadError error = PayloadError::kNone;
  std::string why;
};

Decoded fail(PayloadError e, std::string why) { return {std::nullopt, e, std::move(why)}; }

// Parses with `parse` and checks that it used the payload exactly.
template <typename M, typename Parse>
Decoded decode_as(std::span<const std::uint8_t> payload, Parse parse) {
  Reader r(payload);
  M m{};
  const PayloadError e = parse(r, m);
  if (e != PayloadError::kNone) return fail(e, "a field is out of its range");
  if (!r.ok()) return fail(PayloadError::kShort, "the payload is shorter than its layout");
  if (r.remaining() != 0) return fail(PayloadError::kLong, "the payload is longer than its layout");
  return {Message{std::move(m)}, PayloadError::kNone, {}};
}

constexpr PayloadError kOk = PayloadError::kNone;

// A heartbeat and its echo share one layout.
constexpr auto read_heartbeat = [](Reader& r, auto& m) {
  r.u32(m.token) && r.u32(m.sender_time_ms);
  return kOk;
};

Decoded decode(MessageType type, std::span<const std::uint8_t> p) {
  switch (type) {
    case MessageType::kHello:
      return decode_as<Hello>(p, [](Reader& r, Hello& m) {
        r.u8(m.major) && r.u8(m.minor);
        return kOk;
      });
    case MessageType::kHelloReply:
      return decode_as<HelloReply>(p, [](Reader& r, HelloReply& m) {
        r.u8(m.major) && r.u8(m.minor) && r.flag(m.accepted);
        return kOk;
      });
    case MessageType::kHeartbeat:
      return decode_as<Heartbeat>(p, read_heartbeat);
    case MessageType::kHeartbeatReply:
      return decode_as<HeartbeatReply>(p, read_heartbeat);
    case MessageType::kJointTargets:
      return decode_as<JointTargets>(p, [](Reader& r, JointTargets& m) {
        std::uint8_t n = 0;
        if (!r.u8(n)) return kOk;
        if (n > kMaxJointsPerModule) return PayloadError::kBadValue;
        m.joints.resize(n);
        for (auto& j : m.joints)
          if (!(r.fixed_i32(j.position_rad, kMicro) && r.fixed_u16(j.speed_rad_s, kMilli))) break;
        return kOk;
      });
    case MessageType::kWheelSpeed:
      return decode_as<WheelSpeed>(p, [](Reader& r, WheelSpeed& m) {
        r.fixed_i32(m.speed_rad_s, kMilli);
        return kOk;
      });
    case MessageType::kLatch:
      return decode_as<Latch>(p, [](Reader& r, Latch& m) {
        if (r.u8(m.dock) && r.flag(m.latch) && m.dock > 1) return PayloadError::kBadValue;
        return kOk;
      });
    case MessageType::kAggregate:
      return decode_as<Aggregate>(p, [](Reader& r, Aggregate& m) {
        if (r.u8(m.dock) && m.dock > 1) return PayloadError::kBadValue;
        return kOk;
      });
    case MessageType::kDiscover:
      return decode_as<Discover>(p, [](Reader&, Discover&) { return kOk; });
    case MessageType::kModuleState:
      return decode_as<ModuleState>(p, [](Reader& r, ModuleState& m) {
        std::uint8_t n = 0;
        if (!(r.u32(m.time_ms) && r.u8(n))) return kOk;
        if (n > kMaxJointsPerModule) return PayloadError::kBadValue;
        m.joint_rad.resize(n);
        for (double& q : m.joint_rad)
          if (!r.fixed_i32(q, kMicro)) return kOk;
        std::uint8_t flags = 0;
        if (!r.u8(flags)) return kOk;
        if (flags & 0xF0) return PayloadError::kBadValue;
        m.dock_a = {(flags & 1) != 0, (flags & 2) != 0};
        m.dock_b = {(flags & 4) != 0, (flags & 8) != 0};
        return kOk;
      });
    case MessageType::kWheelState:
      return decode_as<WheelState>(p, [](Reader& r, WheelState& m) {
        r.u32(m.time_ms) && r.fixed_i32(m.speed_rad_s, kMilli);
        return kOk;
      });
    case MessageType::kLatchResult:
      return decode_as<LatchResult>(p, [](Reader& r, LatchResult& m) {
        std::uint8_t n = 0;
        if (!(r.u8(m.dock) && r.flag(m.latched) && r.u8(n))) return kOk;
        if (m.dock > 1 || n > kMaxReasonBytes) return PayloadError::kBadValue;
        for (std::uint8_t i = 0; i < n; ++i) {
          std::uint8_t c = 0;
          if (!r.u8(c)) return kOk;
          m.reason.push_back(static_cast<char>(c));
        }
        return kOk;
      });
    case MessageType::kTopology:
      return decode_as<Topology>(p, [](Reader& r, Topology& m) {
        std::uint8_t n = 0;
        if (!r.u8(n)) return kOk;
        if (n > 32) return PayloadError::kBadValue;
        m.links.resize(n);
        for (Link& l : m.links) {
          std::uint8_t kind = 0;
          if (!(r.u8(l.module) && r.u8(kind) && r.u8(l.joints) && r.u8(l.dock) && r.u8(l.parent) &&
                r.u8(l.parent_dock)))
            return kOk;
          if (kind > 2 || l.dock > 1 || l.parent_dock > 1 || l.joints > kMaxJointsPerModule)
            return PayloadError::kBadValue;
          l.kind = static_cast<ModuleKind>(kind);
        }
        return kOk;
      });
  }
  return fail(PayloadError::kUnknownType, "unknown message type");
}

// Every message type and its name, in the order of the Message variant's
// alternatives (type_of indexes them by the variant's index).
constexpr MessageType kTypes[] = {
    MessageType::kHello,          MessageType::kHelloReply,   MessageType::kHeartbeat,
    MessageType::kHeartbeatReply, MessageType::kJointTargets, MessageType::kWheelSpeed,
    MessageType::kLatch,          MessageType::kAggregate,    MessageType::kDiscover,
    MessageType::kModuleState,    MessageType::kWheelState,   MessageType::kLatchResult,
    MessageType::kTopology};
constexpr const char* kTypeNames[] = {
    "hello",       "hello_reply",  "heartbeat", "heartbeat_reply", "joint_targets",
    "wheel_speed", "latch",        "aggregate", "discover",        "module_state",
    "wheel_state", "latch_result", "topology"};
static_assert(std::size(kTypes) == std::variant_size_v<Message>);
static_assert(std::size(kTypeNames) == std::size(kTypes));

// The type's place in kTypes, or -1 for a byte that is no type.
int type_index(MessageType t) {
  for (std::size_t i = 0; i < std::size(kTypes); ++i)
    if (kTypes[i] == t) return static_cast<int>(i);
  return -1;
}

bool known_type(std::uint8_t t) { return type_index(static_cast<MessageType>(t)) >= 0; }

}  // namespace

MessageType type_of(const Message& m) { return kTypes[m.index()]; }

const char* type_name(MessageType t) {
  const int i = type_index(t);
  return i < 0 ? "unknown" : kTypeNames[i];
}

std::vector<std::uint8_t> encode_payload(const Message& m) {
  Writer w;
  std::visit(Encoder{w}, m);
  return std::move(w.out);
}

std::vector<std::uint8_t> encode_frame(const Frame& f) {
  Writer w;
  w.u8(kStartByte);
  w.u16(static_cast<std::uint16_t>(f.payload.size()));
  w.u8(static_cast<std::uint8_t>(f.type));
  w.u8(f.module);
  w.u16(f.sequence);
  w.out.insert(w.out.end(), f.payload.begin(), f.payload.end());
  w.u16(crc16_ccitt(std::span(w.out).subspan(1)));
  return std::move(w.out);
}

std::vector<std::uint8_t> encode_message(std::uint8_t module, std::uint16_t sequence,
                                         const Message& m) {
  return encode_frame({type_of(m), module, sequence, encode_payload(m)});
}

std::optional<Message> decode_payload(const Frame& f, PayloadError* error, std::string* why) {
  Decoded d = decode(f.type, f.payload);
  if (error) *error = d.error;
  if (why) *why = d.why;
  return std::move(d.message);
}

void FrameReader::reset() {
  buffer_.clear();
  for (auto& s : last_sequence_) s.reset();
}

bool FrameReader::accept_sequence(const Frame& f) {
  auto& last = last_sequence_[f.module];
  if (f.type == MessageType::kHello || f.type == MessageType::kHelloReply || !last) {
    last = f.sequence;
    return true;
  }
  const auto ahead = static_cast<std::uint16_t>(f.sequence - *last);
  if (ahead == 0 || ahead >= 0x8000) return false;
  last = f.sequence;
  return true;
}

void FrameReader::feed(std::span<const std::uint8_t> bytes, const OnMessage& on_message) {
  buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
  std::size_t at = 0;
  // Each pass consumes at least one byte or waits for more: bounded by the buffer.
  while (at < buffer_.size()) {
    if (buffer_[at] != kStartByte) {
      ++at;
      ++counters_.skipped_bytes;
      continue;
    }
    const std::size_t avail = buffer_.size() - at;
    if (avail < kHeaderBytes) break;
    const std::size_t length = buffer_[at + 1] | (buffer_[at + 2] << 8);
    if (length > kMaxPayloadBytes) {
      ++counters_.oversized;
      ++at;  // resynchronise on the next start byte
      continue;
    }
    const std::size_t total = kHeaderBytes + length + kCrcBytes;
    if (avail < total) break;
    const std::span<const std::uint8_t> frame(buffer_.data() + at, total);
    const std::uint16_t crc =
        static_cast<std::uint16_t>(frame[total - 2] | (frame[total - 1] << 8));
    if (crc16_ccitt(frame.subspan(1, total - 3)) != crc) {
      ++counters_.bad_crc;
      ++at;
      continue;
    }
    at += total;
    Frame f;
    f.module = frame[4];
    f.sequence = static_cast<std::uint16_t>(frame[5] | (frame[6] << 8));
    if (!known_type(frame[3])) {
      ++counters_.unknown_type;
      continue;
    }
    f.type = static_cast<MessageType>(frame[3]);
    f.payload.assign(frame.begin() + kHeaderBytes, frame.end() - kCrcBytes);
    PayloadError error = PayloadError::kNone;
    std::optional<Message> m = decode_payload(f, &error);
    if (!m) {
      if (error == PayloadError::kBadValue)
        ++counters_.bad_value;
      else
        ++counters_.short_payload;
      continue;
    }
    if (!accept_sequence(f)) {
      ++counters_.out_of_order;
      continue;
    }
    ++counters_.messages;
    if (on_message) on_message(f, *m);
  }
  buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(at));
}

}  // namespace dock6d::world::hardware::bus
