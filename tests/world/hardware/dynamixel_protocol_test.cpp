// Dynamixel Protocol 2.0 packets byte for byte against the worked examples
// of the ROBOTIS e-Manual (XM430, ID 1 and 2), byte stuffing, and each
// class of malformed packet.
#include "world/hardware/dynamixel_protocol.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "world/hardware/crc.hpp"

namespace dock6d::world::hardware::dxl {
namespace {

using Bytes = std::vector<std::uint8_t>;

std::vector<Packet> read_all(PacketReader& r, const Bytes& wire) {
  std::vector<Packet> out;
  r.feed(wire, [&](const Packet& p) { out.push_back(p); });
  return out;
}

Packet decode_one(const Bytes& wire) {
  PacketReader r;
  const auto got = read_all(r, wire);
  EXPECT_EQ(got.size(), 1u);
  EXPECT_EQ(r.counters().bad_packets(), 0u);
  return got.empty() ? Packet{} : got.front();
}

TEST(DynamixelPacket, PingInstructionAndStatusOfTheSpecification) {
  const Bytes ping_wire = {0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x03, 0x00, 0x01, 0x19, 0x4E};
  EXPECT_EQ(encode_packet(ping(1)), ping_wire);
  // The status: model 1030 (0x0406, XM430-W210), firmware 0x26.
  const Bytes status_wire = {0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x07, 0x00,
                             0x55, 0x00, 0x06, 0x04, 0x26, 0x65, 0x5D};
  EXPECT_EQ(encode_packet(status(1, 0, {0x06, 0x04, 0x26})), status_wire);
  const Packet s = decode_one(status_wire);
  EXPECT_EQ(s.id, 1);
  EXPECT_EQ(s.instruction, Instruction::kStatus);
  EXPECT_EQ(s.error, 0);
  EXPECT_EQ(le_value(std::span(s.params).first(2)), 1030u);
}

TEST(DynamixelPacket, ReadPresentPositionOfTheSpecification) {
  // Read 4 bytes of Present Position (132) of ID 1; it answers 166.
  const Bytes read_wire = {0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x07, 0x00,
                           0x02, 0x84, 0x00, 0x04, 0x00, 0x1D, 0x15};
  EXPECT_EQ(encode_packet(read(1, xseries::kPresentPosition, 4)), read_wire);
  const auto req = parse_read(decode_one(read_wire));
  ASSERT_TRUE(req);
  EXPECT_EQ(req->address, 132);
  EXPECT_EQ(req->length, 4);
  const Bytes answer = {0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x08, 0x00, 0x55,
                        0x00, 0xA6, 0x00, 0x00, 0x00, 0x8C, 0xC0};
  EXPECT_EQ(encode_packet(status(1, 0, le_bytes(166, 4))), answer);
  EXPECT_EQ(le_value(decode_one(answer).params), 166u);
}

TEST(DynamixelPacket, WriteGoalPositionOfTheSpecification) {
  // Write 512 to Goal Position (116) of ID 1, and its empty status.
  const Bytes wire = {0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x09, 0x00, 0x03,
                      0x74, 0x00, 0x00, 0x02, 0x00, 0x00, 0xCA, 0x89};
  EXPECT_EQ(encode_packet(write(1, xseries::kGoalPosition, le_bytes(512, 4))), wire);
  const auto req = parse_write(decode_one(wire));
  ASSERT_TRUE(req);
  EXPECT_EQ(req->address, 116);
  EXPECT_EQ(le_value(req->data), 512u);
  EXPECT_EQ(encode_packet(status(1, 0, {})),
            (Bytes{0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x04, 0x00, 0x55, 0x00, 0xA1, 0x0C}));
}

TEST(DynamixelPacket, SyncReadOfTheSpecification) {
  // Present Position (132, 4 bytes) of IDs 1 and 2 in one exchange.
  const Bytes wire = {0xFF, 0xFF, 0xFD, 0x00, 0xFE, 0x09, 0x00, 0x82,
                      0x84, 0x00, 0x04, 0x00, 0x01, 0x02, 0xCE, 0xFA};
  const Bytes ids = {1, 2};
  EXPECT_EQ(encode_packet(sync_read(132, 4, ids)), wire);
  const auto req = parse_sync_read(decode_one(wire));
  ASSERT_TRUE(req);
  EXPECT_EQ(req->address, 132);
  EXPECT_EQ(req->length, 4);
  EXPECT_EQ(req->ids, ids);
}

TEST(DynamixelPacket, SyncWriteOfTheSpecification) {
  // Goal Position (116, 4 bytes): ID 1 to 150, ID 2 to 170.
  const Bytes wire = {0xFF, 0xFF, 0xFD, 0x00, 0xFE, 0x11, 0x00, 0x83, 0x74, 0x00, 0x04, 0x00,
                      0x01, 0x96, 0x00, 0x00, 0x00, 0x02, 0xAA, 0x00, 0x00, 0x00, 0x82, 0x87};
  EXPECT_EQ(encode_packet(sync_write(116, 4, {{1, le_bytes(150, 4)}, {2, le_bytes(170, 4)}})),
            wire);
  const auto req = parse_sync_write(decode_one(wire));
  ASSERT_TRUE(req);
  ASSERT_EQ(req->items.size(), 2u);
  EXPECT_EQ(req->items[0].id, 1);
  EXPECT_EQ(le_value(req->items[0].data), 150u);
  EXPECT_EQ(req->items[1].id, 2);
  EXPECT_EQ(le_value(req->items[1].data), 170u);
}

TEST(DynamixelPacket, ByteStuffingRoundTrips) {
  // FF FF FD in the parameters gets an FD after it and LEN counts it.
  const Packet p = write(3, 200, Bytes{0xFF, 0xFF, 0xFD, 0x11, 0xFF, 0xFF, 0xFD});
  const Bytes wire = encode_packet(p);
  EXPECT_EQ(wire[5] | (wire[6] << 8), 1 + 2 + 7 + 2 + 2);  // inst, addr, data, 2 stuffed, crc
  const Packet back = decode_one(wire);
  EXPECT_EQ(back, p);
}

TEST(DynamixelPacket, StatusWithAnErrorKeepsIt) {
  const Packet s = status(7, 0x80 | 0x04, le_bytes(3, 2));
  EXPECT_EQ(decode_one(encode_packet(s)), s);
}

TEST(DynamixelReader, SplitFeedsAndNoiseBetweenPackets) {
  Bytes stream = {0x00, 0xFF, 0x13};
  for (int i = 0; i < 5; ++i) {
    const Bytes w = encode_packet(write(static_cast<std::uint8_t>(i), 116, le_bytes(i * 100, 4)));
    stream.insert(stream.end(), w.begin(), w.end());
    stream.push_back(0xFF);  // a stray byte
  }
  PacketReader r;
  std::vector<Packet> got;
  for (std::size_t at = 0; at < stream.size(); at += 3) {
    const std::size_t n = std::min<std::size_t>(3, stream.size() - at);
    r.feed(std::span(stream).subspan(at, n), [&](const Packet& p) { got.push_back(p); });
  }
  ASSERT_EQ(got.size(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(le_value(parse_write(got[i])->data), i * 100u);
  EXPECT_EQ(r.counters().bad_packets(), 0u);
  EXPECT_GT(r.counters().skipped_bytes, 0u);
}

TEST(DynamixelReader, EachMalformedClassIsCountedAndDropped) {
  const Bytes good = encode_packet(ping(1));
  PacketReader r;
  // Bad CRC.
  Bytes bad_crc = good;
  bad_crc.back() ^= 0x01;
  EXPECT_TRUE(read_all(r, bad_crc).empty());
  EXPECT_EQ(r.counters().bad_crc, 1u);
  // Oversized LEN.
  EXPECT_TRUE(read_all(r, {0xFF, 0xFF, 0xFD, 0x00, 0x01, 0xFF, 0xFF}).empty());
  EXPECT_EQ(r.counters().oversized, 1u);
  // Too short for an instruction and a CRC.
  EXPECT_TRUE(read_all(r, {0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x02, 0x00}).empty());
  EXPECT_EQ(r.counters().short_packet, 1u);
  // Unknown instruction (0x7F) with a valid CRC.
  Packet unknown = ping(1);
  Bytes w = encode_packet(unknown);
  w[7] = 0x7F;
  const std::uint16_t crc = crc16_dynamixel(std::span(w).first(w.size() - 2));
  w[w.size() - 2] = static_cast<std::uint8_t>(crc);
  w[w.size() - 1] = static_cast<std::uint8_t>(crc >> 8);
  EXPECT_TRUE(read_all(r, w).empty());
  EXPECT_EQ(r.counters().unknown_instruction, 1u);
  // A status packet without its error byte.
  Bytes s = {0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x03, 0x00, 0x55};
  const std::uint16_t scrc = crc16_dynamixel(s);
  s.push_back(static_cast<std::uint8_t>(scrc));
  s.push_back(static_cast<std::uint8_t>(scrc >> 8));
  EXPECT_TRUE(read_all(r, s).empty());
  EXPECT_EQ(r.counters().short_packet, 2u);
  // The reader still reads a good packet after all that.
  EXPECT_EQ(read_all(r, good).size(), 1u);
}

TEST(DynamixelPacket, ParseRejectsParametersThatDoNotFit) {
  EXPECT_FALSE(parse_read(Packet{1, Instruction::kRead, 0, {0x84, 0x00}}));
  EXPECT_FALSE(parse_sync_write(
      Packet{kBroadcastId, Instruction::kSyncWrite, 0, {0x74, 0x00, 0x04, 0x00, 0x01, 0x96}}));
  EXPECT_FALSE(parse_sync_read(Packet{kBroadcastId, Instruction::kSyncRead, 0, {0x84, 0x00}}));
}

}  // namespace
}  // namespace dock6d::world::hardware::dxl
