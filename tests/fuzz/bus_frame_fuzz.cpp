// libFuzzer target for the module bus's frame reader (world/hardware/
// bus_protocol): no byte stream, however broken, may crash it, hang it or
// make it hold more than one frame's bytes. The input is fed in pieces
// whose sizes come from the input itself; every message the reader accepts
// must survive a second trip through the codec unchanged.
#include <cstddef>
#include <cstdint>
#include <span>

#include "world/hardware/bus_protocol.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace dock6d::world::hardware::bus;
  FrameReader reader;
  const std::size_t step = size > 0 ? 1 + data[0] % 64 : 1;
  const auto check = [](const Frame& f, const Message& m) {
    if (type_of(m) != f.type) __builtin_trap();
    const auto again = encode_message(f.module, f.sequence, m);
    FrameReader second;
    int n = 0;
    second.feed(again, [&](const Frame& g, const Message& m2) {
      ++n;
      if (encode_payload(m2) != encode_payload(m) || g.sequence != f.sequence) __builtin_trap();
    });
    if (n != 1) __builtin_trap();
  };
  for (std::size_t at = 0; at < size; at += step) {
    const std::size_t n = at + step <= size ? step : size - at;
    reader.feed(std::span(data + at, n), check);
  }
  const ReaderCounters& c = reader.counters();
  if (c.messages + c.bad_frames() > size) __builtin_trap();  // each costs at least one byte
  return 0;
}
