// Dynamixel Protocol 2.0 packets; see dynamixel_protocol.hpp.
#include "world/hardware/dynamixel_protocol.hpp"

#include "world/hardware/crc.hpp"

namespace dock6d::world::hardware::dxl {
namespace {

constexpr std::uint8_t kHeader[4] = {0xFF, 0xFF, 0xFD, 0x00};

void put_u16(std::vector<std::uint8_t>& out, std::uint16_t v) {
  out.push_back(static_cast<std::uint8_t>(v));
  out.push_back(static_cast<std::uint8_t>(v >> 8));
}

std::uint16_t get_u16(std::span<const std::uint8_t> b, std::size_t at) {
  return static_cast<std::uint16_t>(b[at] | (b[at + 1] << 8));
}

// Appends `body` (INST..PARAM) stuffing an FD after every FF FF FD.
void append_stuffed(std::vector<std::uint8_t>& out, std::span<const std::uint8_t> body) {
  for (std::size_t i = 0; i < body.size(); ++i) {
    out.push_back(body[i]);
    if (i >= 2 && body[i] == 0xFD && body[i - 1] == 0xFF && body[i - 2] == 0xFF)
      out.push_back(0xFD);
  }
}

// Removes the stuffing; false when an FF FF FD is not followed by FD.
bool unstuff(std::span<const std::uint8_t> wire, std::vector<std::uint8_t>& body) {
  body.clear();
  for (std::size_t i = 0; i < wire.size(); ++i) {
    body.push_back(wire[i]);
    const std::size_t n = body.size();
    if (n >= 3 && body[n - 1] == 0xFD && body[n - 2] == 0xFF && body[n - 3] == 0xFF) {
      if (i + 1 >= wire.size() || wire[i + 1] != 0xFD) return false;
      ++i;  // the stuffed FD
    }
  }
  return true;
}

}  // namespace

bool is_instruction(std::uint8_t byte) {
  switch (static_cast<Instruction>(byte)) {
    case Instruction::kPing:
    case Instruction::kRead:
    case Instruction::kWrite:
    case Instruction::kRegWrite:
    case Instruction::kAction:
    case Instruction::kFactoryReset:
    case Instruction::kReboot:
    case Instruction::kClear:
    case Instruction::kStatus:
    case Instruction::kSyncRead:
    case Instruction::kSyncWrite:
    case Instruction::kBulkRead:
    case Instruction::kBulkWrite:
      return true;
  }
  return false;
}

std::vector<std::uint8_t> encode_packet(const Packet& p) {
  std::vector<std::uint8_t> body;
  body.reserve(p.params.size() + 2);
  body.push_back(static_cast<std::uint8_t>(p.instruction));
  if (p.instruction == Instruction::kStatus) body.push_back(p.error);
  body.insert(body.end(), p.params.begin(), p.params.end());
  std::vector<std::uint8_t> out(kHeader, kHeader + 4);
  out.push_back(p.id);
  put_u16(out, 0);  // LEN, filled in below
  append_stuffed(out, body);
  const std::size_t len = out.size() - kHeaderBytes + 2;
  out[5] = static_cast<std::uint8_t>(len);
  out[6] = static_cast<std::uint8_t>(len >> 8);
  put_u16(out, crc16_dynamixel(out));
  return out;
}

Packet ping(std::uint8_t id) { return {id, Instruction::kPing, 0, {}}; }

Packet read(std::uint8_t id, std::uint16_t address, std::uint16_t length) {
  Packet p{id, Instruction::kRead, 0, {}};
  put_u16(p.params, address);
  put_u16(p.params, length);
  return p;
}

Packet write(std::uint8_t id, std::uint16_t address, std::span<const std::uint8_t> data) {
  Packet p{id, Instruction::kWrite, 0, {}};
  put_u16(p.params, address);
  p.params.insert(p.params.end(), data.begin(), data.end());
  return p;
}

Packet sync_read(std::uint16_t address, std::uint16_t length, std::span<const std::uint8_t> ids) {
  Packet p{kBroadcastId, Instruction::kSyncRead, 0, {}};
  put_u16(p.params, address);
  put_u16(p.params, length);
  p.params.insert(p.params.end(), ids.begin(), ids.end());
  return p;
}

Packet sync_write(std::uint16_t address, std::uint16_t length,
                  const std::vector<SyncWriteItem>& items) {
  Packet p{kBroadcastId, Instruction::kSyncWrite, 0, {}};
  put_u16(p.params, address);
  put_u16(p.params, length);
  for (const auto& it : items) {
    p.params.push_back(it.id);
    for (std::uint16_t i = 0; i < length; ++i)
      p.params.push_back(i < it.data.size() ? it.data[i] : 0);
  }
  return p;
}

Packet status(std::uint8_t id, std::uint8_t error, std::vector<std::uint8_t> params) {
  return {id, Instruction::kStatus, error, std::move(params)};
}

std::optional<ReadRequest> parse_read(const Packet& p) {
  if (p.instruction != Instruction::kRead || p.params.size() != 4) return std::nullopt;
  return ReadRequest{get_u16(p.params, 0), get_u16(p.params, 2)};
}

std::optional<WriteRequest> parse_write(const Packet& p) {
  if (p.instruction != Instruction::kWrite || p.params.size() < 3) return std::nullopt;
  return WriteRequest{get_u16(p.params, 0), {p.params.begin() + 2, p.params.end()}};
}

std::optional<SyncReadRequest> parse_sync_read(const Packet& p) {
  if (p.instruction != Instruction::kSyncRead || p.params.size() < 5) return std::nullopt;
  SyncReadRequest r{get_u16(p.params, 0), get_u16(p.params, 2), {}};
  if (r.length == 0) return std::nullopt;
  r.ids.assign(p.params.begin() + 4, p.params.end());
  return r;
}

std::optional<SyncWriteRequest> parse_sync_write(const Packet& p) {
  if (p.instruction != Instruction::kSyncWrite || p.params.size() < 4) return std::nullopt;
  SyncWriteRequest r{get_u16(p.params, 0), get_u16(p.params, 2), {}};
  const std::size_t item = std::size_t{r.length} + 1;
  const std::size_t rest = p.params.size() - 4;
  if (r.length == 0 || rest == 0 || rest % item != 0) return std::nullopt;
  for (std::size_t at = 4; at < p.params.size(); at += item)
    r.items.push_back({p.params[at],
                       {p.params.begin() + static_cast<std::ptrdiff_t>(at + 1),
                        p.params.begin() + static_cast<std::ptrdiff_t>(at + item)}});
  return r;
}

std::vector<std::uint8_t> le_bytes(std::uint32_t value, int count) {
  std::vector<std::uint8_t> out;
  for (int i = 0; i < count; ++i) out.push_back(static_cast<std::uint8_t>(value >> (8 * i)));
  return out;
}

std::uint32_t le_value(std::span<const std::uint8_t> bytes) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < bytes.size() && i < 4; ++i)
    v |= static_cast<std::uint32_t>(bytes[i]) << (8 * i);
  return v;
}

void PacketReader::feed(std::span<const std::uint8_t> bytes, const OnPacket& on_packet) {
  buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
  std::size_t at = 0;
  std::vector<std::uint8_t> body;
  while (at < buffer_.size()) {
    const std::size_t avail = buffer_.size() - at;
    // Match the header as far as the bytes go; a partial match waits for more.
    std::size_t matched = 0;
    while (matched < 4 && matched < avail && buffer_[at + matched] == kHeader[matched]) ++matched;
    if (matched < 4 && matched < avail) {
      ++at;
      ++counters_.skipped_bytes;
      continue;
    }
    if (avail < kHeaderBytes) break;
    const std::size_t len = get_u16(buffer_, at + 5);
    if (len > kMaxLength) {
      ++counters_.oversized;
      ++at;
      continue;
    }
    if (len < 3) {  // not even an instruction and the CRC
      ++counters_.short_packet;
      ++at;
      continue;
    }
    const std::size_t total = kHeaderBytes + len;
    if (avail < total) break;
    const std::span<const std::uint8_t> wire(buffer_.data() + at, total);
    const std::uint16_t crc = get_u16(wire, total - 2);
    if (crc16_dynamixel(wire.first(total - 2)) != crc) {
      ++counters_.bad_crc;
      ++at;
      continue;
    }
    at += total;
    if (!unstuff(wire.subspan(kHeaderBytes, len - 2), body)) {
      ++counters_.bad_stuffing;
      continue;
    }
    if (!is_instruction(body[0])) {
      ++counters_.unknown_instruction;
      continue;
    }
    Packet p;
    p.id = wire[4];
    p.instruction = static_cast<Instruction>(body[0]);
    std::size_t first_param = 1;
    if (p.instruction == Instruction::kStatus) {
      if (body.size() < 2) {
        ++counters_.short_packet;
        continue;
      }
      p.error = body[1];
      first_param = 2;
    }
    p.params.assign(body.begin() + static_cast<std::ptrdiff_t>(first_param), body.end());
    ++counters_.packets;
    if (on_packet) on_packet(p);
  }
  buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(at));
}

}  // namespace dock6d::world::hardware::dxl
