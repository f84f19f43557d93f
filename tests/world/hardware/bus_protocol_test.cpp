// The module bus codec: every message round-trips through its frame, the
// frame layout is PROTOCOL.md's, and each malformed-frame class is counted
// and dropped without disturbing the frames around it.
#include "world/hardware/bus_protocol.hpp"

#include <gtest/gtest.h>

#include <random>

#include "world/hardware/crc.hpp"

namespace dock6d::world::hardware::bus {
namespace {

using Bytes = std::vector<std::uint8_t>;

std::vector<Message> all_messages() {
  return {
      Hello{1, 0},
      HelloReply{1, 3, false},
      Heartbeat{0xDEADBEEF, 123456},
      HeartbeatReply{7, 99},
      JointTargets{{{0.5, 1.2}, {-1.25, 0.25}, {3.0, 0.0}}},
      WheelSpeed{17.5},
      Latch{1, true},
      Latch{0, false},
      Aggregate{1},
      Discover{},
      ModuleState{1500, {0.1, -0.2, 0.3}, {true, false}, {false, true}},
      WheelState{42, 12.345},
      LatchResult{1, false, "outside the capture envelope"},
      Topology{{{1, ModuleKind::kWheel, 0, 0, kHostId, 0},
                {2, ModuleKind::kArm, 3, 0, kHostId, 1},
                {3, ModuleKind::kArm, 3, 0, 2, 1},
                {4, ModuleKind::kHeld, 3, 1, 3, 1}}},
  };
}

// Equality of decoded messages within the wire's resolution.
void expect_same(const Message& a, const Message& b) {
  ASSERT_EQ(a.index(), b.index());
  EXPECT_EQ(encode_payload(a), encode_payload(b));
}

TEST(BusFrame, EveryMessageRoundTrips) {
  std::uint16_t seq = 100;
  for (const Message& m : all_messages()) {
    const Bytes wire = encode_message(5, seq, m);
    FrameReader r;
    int n = 0;
    r.feed(wire, [&](const Frame& f, const Message& got) {
      ++n;
      EXPECT_EQ(f.type, type_of(m));
      EXPECT_EQ(f.module, 5);
      EXPECT_EQ(f.sequence, seq);
      expect_same(got, m);
    });
    EXPECT_EQ(n, 1) << type_name(type_of(m));
    EXPECT_EQ(r.counters().bad_frames(), 0u);
    ++seq;
  }
}

TEST(BusFrame, ValuesKeepTheWireResolution) {
  const Bytes wire = encode_message(2, 1, ModuleState{9, {0.1234567, -2.5}, {}, {true, true}});
  FrameReader r;
  r.feed(wire, [](const Frame&, const Message& m) {
    const auto& s = std::get<ModuleState>(m);
    ASSERT_EQ(s.joint_rad.size(), 2u);
    EXPECT_NEAR(s.joint_rad[0], 0.1234567, 0.5e-6);  // microradians
    EXPECT_DOUBLE_EQ(s.joint_rad[1], -2.5);
    EXPECT_TRUE(s.dock_b.latched);
    EXPECT_TRUE(s.dock_b.contact);
    EXPECT_FALSE(s.dock_a.latched);
  });
  EXPECT_EQ(r.counters().messages, 1u);
}

TEST(BusFrame, LayoutIsThatOfTheProtocolDocument) {
  // WheelSpeed 10 rad/s to module 1, sequence 0x0203: A5 | 04 00 | 11 | 01 |
  // 03 02 | 10 27 00 00 (10000 mrad/s) | CRC-16/CCITT-FALSE over bytes 1..10.
  const Bytes wire = encode_message(1, 0x0203, WheelSpeed{10.0});
  const Bytes head = {0xA5, 0x04, 0x00, 0x11, 0x01, 0x03, 0x02, 0x10, 0x27, 0x00, 0x00};
  ASSERT_EQ(wire.size(), head.size() + 2);
  EXPECT_TRUE(std::equal(head.begin(), head.end(), wire.begin()));
  const std::uint16_t crc = crc16_ccitt(std::span(head).subspan(1));
  EXPECT_EQ(wire[11], crc & 0xFF);
  EXPECT_EQ(wire[12], crc >> 8);
}

TEST(BusFrame, OutOfRangeValuesSaturateOnTheWire) {
  const Bytes wire = encode_message(1, 1, JointTargets{{{1e9, -5.0}}});
  FrameReader r;
  r.feed(wire, [](const Frame&, const Message& m) {
    const auto& t = std::get<JointTargets>(m);
    EXPECT_NEAR(t.joints[0].position_rad, 2147.483647, 1e-6);
    EXPECT_EQ(t.joints[0].speed_rad_s, 0.0);  // speeds are unsigned
  });
  EXPECT_EQ(r.counters().messages, 1u);
}

// Recomputes the CRC after the test has edited a frame's bytes.
void reseal(Bytes& w) {
  const std::uint16_t crc = crc16_ccitt(std::span(w).subspan(1, w.size() - 3));
  w[w.size() - 2] = static_cast<std::uint8_t>(crc);
  w[w.size() - 1] = static_cast<std::uint8_t>(crc >> 8);
}

TEST(BusReader, EachMalformedClassIsCountedAndDropped) {
  FrameReader r;
  int accepted = 0;
  const auto feed = [&](const Bytes& b) {
    r.feed(b, [&](const Frame&, const Message&) { ++accepted; });
  };
  // Bad checksum.
  Bytes bad = encode_message(2, 1, WheelSpeed{3});
  bad[8] ^= 0x40;
  feed(bad);
  EXPECT_EQ(r.counters().bad_crc, 1u);
  // Oversized length field.
  feed({0xA5, 0xFF, 0x7F, 0x11, 0x01, 0x00, 0x00});
  EXPECT_EQ(r.counters().oversized, 1u);
  // Short payload: a wheel speed of 2 bytes.
  Bytes shrt = {0xA5, 0x02, 0x00, 0x11, 0x02, 0x05, 0x00, 0x10, 0x27, 0, 0};
  reseal(shrt);
  feed(shrt);
  EXPECT_EQ(r.counters().short_payload, 1u);
  // Unknown type 0x7E.
  Bytes unk = encode_message(2, 6, Discover{});
  unk[3] = 0x7E;
  reseal(unk);
  feed(unk);
  EXPECT_EQ(r.counters().unknown_type, 1u);
  // A field out of range: 9 joints.
  Bytes many = encode_message(2, 7, JointTargets{{{0, 0}}});
  many[7] = 9;
  reseal(many);
  feed(many);
  EXPECT_EQ(r.counters().bad_value, 1u);
  // Out of order: 10 then 9 (and 10 again) from the same module.
  feed(encode_message(3, 10, WheelSpeed{1}));
  feed(encode_message(3, 9, WheelSpeed{1}));
  feed(encode_message(3, 10, WheelSpeed{1}));
  EXPECT_EQ(r.counters().out_of_order, 2u);
  EXPECT_EQ(accepted, 1);
  // Good frames still come through, and the sequence wraps.
  feed(encode_message(4, 0xFFFF, WheelSpeed{1}));
  feed(encode_message(4, 0x0000, WheelSpeed{1}));
  EXPECT_EQ(accepted, 3);
  EXPECT_EQ(r.counters().out_of_order, 2u);
}

TEST(BusReader, HelloRestartsTheSendersSequence) {
  FrameReader r;
  int accepted = 0;
  const auto on = [&](const Frame&, const Message&) { ++accepted; };
  r.feed(encode_message(0, 500, Heartbeat{}), on);
  r.feed(encode_message(0, 0, Hello{}), on);
  r.feed(encode_message(0, 1, Heartbeat{}), on);
  EXPECT_EQ(accepted, 3);
  EXPECT_EQ(r.counters().out_of_order, 0u);
}

TEST(BusReader, ResynchronisesInsideNoiseAndSplitFeeds) {
  // Frames between random noise, fed in random pieces: every frame whose
  // bytes were left intact is read, in order, and the reader never holds
  // more than its buffer's worth.
  std::mt19937 rng(16);
  std::uniform_int_distribution<int> byte(0, 255), piece(1, 40), noise_len(0, 12);
  Bytes stream;
  const int frames = 200;
  for (int i = 0; i < frames; ++i) {
    for (int k = noise_len(rng); k > 0; --k) {
      int b = byte(rng);
      if (b == kStartByte) b = 0;  // a stray start byte would delay, not lose, frames
      stream.push_back(static_cast<std::uint8_t>(b));
    }
    const Bytes w = encode_message(2, static_cast<std::uint16_t>(i + 1),
                                   WheelState{static_cast<std::uint32_t>(i), 0.5 * i});
    stream.insert(stream.end(), w.begin(), w.end());
  }
  FrameReader r;
  std::vector<std::uint32_t> got;
  for (std::size_t at = 0; at < stream.size();) {
    const std::size_t n = std::min<std::size_t>(piece(rng), stream.size() - at);
    r.feed(std::span(stream).subspan(at, n),
           [&](const Frame&, const Message& m) { got.push_back(std::get<WheelState>(m).time_ms); });
    at += n;
  }
  ASSERT_EQ(got.size(), static_cast<std::size_t>(frames));
  for (int i = 0; i < frames; ++i) EXPECT_EQ(got[i], static_cast<std::uint32_t>(i));
  EXPECT_EQ(r.counters().bad_frames(), 0u);
}

TEST(BusReader, StrayStartBytesInNoiseLoseNoFrames) {
  // A0 A5 (a start byte in the noise) then a real frame: the false frame
  // fails its CRC once enough bytes came, and the reader finds the real one.
  Bytes stream = {0x00, kStartByte, 0x03, 0x00};
  const Bytes w = encode_message(2, 1, WheelState{5, 1.0});
  stream.insert(stream.end(), w.begin(), w.end());
  for (int i = 0; i < 8; ++i) stream.push_back(0);
  FrameReader r;
  int n = 0;
  r.feed(stream, [&](const Frame&, const Message&) { ++n; });
  EXPECT_EQ(n, 1);
  EXPECT_EQ(r.counters().bad_crc, 1u);
}

}  // namespace
}  // namespace dock6d::world::hardware::bus
