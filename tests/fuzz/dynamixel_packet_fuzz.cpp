// libFuzzer target for the Dynamixel Protocol 2.0 packet reader
// (world/hardware/dynamixel_protocol): no byte stream may crash or hang it.
// The input is fed in pieces whose sizes come from the input; every packet
// read must encode back to a packet that reads the same, and the parameter
// parsers must take whatever a packet holds.
#include <cstddef>
#include <cstdint>
#include <span>

#include "world/hardware/dynamixel_protocol.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace dock6d::world::hardware::dxl;
  PacketReader reader;
  const std::size_t step = size > 0 ? 1 + data[0] % 64 : 1;
  const auto check = [](const Packet& p) {
    PacketReader second;
    int n = 0;
    second.feed(encode_packet(p), [&](const Packet& q) {
      ++n;
      if (!(q == p)) __builtin_trap();
    });
    if (n != 1) __builtin_trap();
    if (const auto w = parse_sync_write(p))
      for (const auto& item : w->items)
        if (item.data.size() != w->length) __builtin_trap();
    (void)parse_read(p);
    (void)parse_write(p);
    (void)parse_sync_read(p);
  };
  for (std::size_t at = 0; at < size; at += step) {
    const std::size_t n = at + step <= size ? step : size - at;
    reader.feed(std::span(data + at, n), check);
  }
  return 0;
}
