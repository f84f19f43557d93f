// The byte links a bus runs over: a serial port or a TCP stream, behind one
// small interface, on standalone Asio. Every call has a timeout; a link that
// breaks closes itself (`connected()` turns false) and is opened again with
// `connect()`; nothing here blocks past its timeout.
//
//   auto address = parse_bus_address("tcp://127.0.0.1:7000", &why);   // or
//   serial:/dev/ttyUSB0@1000000 auto link = make_transport(*address); if (!link->connect(1.0,
//   &why)) ...; link->write_all(bytes, 0.1); std::size_t n = link->read_some(buffer, 0.005); // 0:
//   nothing came in time
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>

namespace dock6d::world::hardware {

struct BusAddress {
  enum class Kind { kTcp, kSerial };
  Kind kind = Kind::kTcp;
  std::string host;  // tcp
  std::uint16_t port = 0;
  std::string device;         // serial
  unsigned baud = 1'000'000;  // serial: 8 data bits, no parity, 1 stop bit, no flow control
  std::string to_string() const;
};

// "tcp://HOST:PORT" or "serial:DEVICE[@BAUD]"; nullopt with the reason.
std::optional<BusAddress> parse_bus_address(const std::string& url, std::string* why);

class Transport {
 public:
  virtual ~Transport() = default;
  // Opens the link (again, after a break) within timeout_s; false with why.
  virtual bool connect(double timeout_s, std::string* why) = 0;
  virtual bool connected() const = 0;
  virtual void disconnect() = 0;
  // Writes every byte within timeout_s; false when it could not (the link
  // is then closed).
  virtual bool write_all(std::span<const std::uint8_t> bytes, double timeout_s) = 0;
  // Reads what arrives within timeout_s, at most into.size() bytes; 0 when
  // nothing came (or the link broke: see connected()).
  virtual std::size_t read_some(std::span<std::uint8_t> into, double timeout_s) = 0;
  virtual std::string name() const = 0;
};

std::unique_ptr<Transport> make_transport(const BusAddress& address);

}  // namespace dock6d::world::hardware
