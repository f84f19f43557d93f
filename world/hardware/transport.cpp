// Asio links: synchronous calls with timeouts made of an asynchronous
// operation and io_context::run_for, cancelled when the time is up.
#include "world/hardware/transport.hpp"

#include <asio.hpp>
#include <charconv>
#include <chrono>

namespace dock6d::world::hardware {
namespace {

std::chrono::steady_clock::duration to_duration(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(s > 0 ? s : 0));
}

// Runs the started operation until `done` or the timeout; on timeout cancels
// it (`cancel`) and lets its handler run. Returns true when it completed.
template <typename Cancel>
bool run_until(asio::io_context& io, const bool& done, double timeout_s, Cancel cancel) {
  io.restart();
  const auto deadline = std::chrono::steady_clock::now() + to_duration(timeout_s);
  while (!done && std::chrono::steady_clock::now() < deadline) io.run_one_until(deadline);
  if (done) return true;
  cancel();
  io.restart();
  io.run();  // the cancelled handler
  return false;
}

template <typename Stream>
class AsioLink : public Transport {
 public:
  bool connected() const override { return open_; }

  bool write_all(std::span<const std::uint8_t> bytes, double timeout_s) override {
    if (!open_) return false;
    bool done = false;
    std::error_code ec;
    asio::async_write(*stream_, asio::buffer(bytes.data(), bytes.size()),
                      [&](std::error_code e, std::size_t) {
                        ec = e;
                        done = true;
                      });
    if (!run_until(io_, done, timeout_s, [&] { cancel(); }) || ec) {
      disconnect();
      return false;
    }
    return true;
  }

  std::size_t read_some(std::span<std::uint8_t> into, double timeout_s) override {
    if (!open_ || into.empty()) return 0;
    bool done = false;
    std::error_code ec;
    std::size_t n = 0;
    stream_->async_read_some(asio::buffer(into.data(), into.size()),
                             [&](std::error_code e, std::size_t k) {
                               ec = e;
                               n = k;
                               done = true;
                             });
    run_until(io_, done, timeout_s, [&] { cancel(); });
    if (ec && ec != asio::error::operation_aborted) {
      disconnect();
      return n;
    }
    return n;
  }

  void disconnect() override {
    if (stream_) {
      std::error_code ignored;
      stream_->close(ignored);
    }
    open_ = false;
  }

 protected:
  void cancel() {
    std::error_code ignored;
    stream_->cancel(ignored);
  }
  asio::io_context io_;
  std::unique_ptr<Stream> stream_;
  bool open_ = false;
};

class TcpLink final : public AsioLink<asio::ip::tcp::socket> {
 public:
  explicit TcpLink(BusAddress a) : address_(std::move(a)) {}
  ~TcpLink() override { disconnect(); }

  bool connect(double timeout_s, std::string* why) override {
    disconnect();
    std::error_code ec;
    const auto ip = asio::ip::make_address(address_.host, ec);
    if (ec) {
      if (why) *why = "not an IP address: " + address_.host;
      return false;
    }
    stream_ = std::make_unique<asio::ip::tcp::socket>(io_);
    bool done = false;
    stream_->async_connect({ip, address_.port}, [&](std::error_code e) {
      ec = e;
      done = true;
    });
    if (!run_until(io_, done, timeout_s, [&] { disconnect(); })) {
      if (why) *why = "no connection to " + name() + " within the timeout";
      disconnect();
      return false;
    }
    if (ec) {
      if (why) *why = "cannot connect to " + name() + ": " + ec.message();
      disconnect();
      return false;
    }
    stream_->set_option(asio::ip::tcp::no_delay(true), ec);
    open_ = true;
    return true;
  }
  std::string name() const override { return address_.to_string(); }

 private:
  BusAddress address_;
};

class SerialLink final : public AsioLink<asio::serial_port> {
 public:
  explicit SerialLink(BusAddress a) : address_(std::move(a)) {}
  ~SerialLink() override { disconnect(); }

  bool connect(double, std::string* why) override {
    disconnect();
    stream_ = std::make_unique<asio::serial_port>(io_);
    std::error_code ec;
    stream_->open(address_.device, ec);
    using sp = asio::serial_port_base;
    if (!ec) stream_->set_option(sp::baud_rate(address_.baud), ec);
    if (!ec) stream_->set_option(sp::character_size(8), ec);
    if (!ec) stream_->set_option(sp::parity(sp::parity::none), ec);
    if (!ec) stream_->set_option(sp::stop_bits(sp::stop_bits::one), ec);
    if (!ec) stream_->set_option(sp::flow_control(sp::flow_control::none), ec);
    if (ec) {
      if (why) *why = "cannot open " + name() + ": " + ec.message();
      disconnect();
      return false;
    }
    open_ = true;
    return true;
  }
  std::string name() const override { return address_.to_string(); }

 private:
  BusAddress address_;
};

bool parse_unsigned(const std::string& s, unsigned long max, unsigned long& out) {
  if (s.empty()) return false;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && p == s.data() + s.size() && out <= max && out > 0;
}

}  // namespace

std::string BusAddress::to_string() const {
  if (kind == Kind::kTcp) return "tcp://" + host + ":" + std::to_string(port);
  return "serial:" + device + "@" + std::to_string(baud);
}

std::optional<BusAddress> parse_bus_address(const std::string& url, std::string* why) {
  BusAddress a;
  const auto fail = [&](const std::string& m) -> std::optional<BusAddress> {
    if (why) *why = "--bus " + url + ": " + m;
    return std::nullopt;
  };
  if (url.rfind("tcp://", 0) == 0) {
    const std::string rest = url.substr(6);
    const auto colon = rest.rfind(':');
    if (colon == std::string::npos || colon == 0) return fail("expected tcp://HOST:PORT");
    unsigned long port = 0;
    if (!parse_unsigned(rest.substr(colon + 1), 65535, port))
      return fail("the port must be 1..65535");
    a.kind = BusAddress::Kind::kTcp;
    a.host = rest.substr(0, colon);
    a.port = static_cast<std::uint16_t>(port);
    return a;
  }
  if (url.rfind("serial:", 0) == 0) {
    std::string rest = url.substr(7);
    const auto at = rest.rfind('@');
    if (at != std::string::npos) {
      unsigned long baud = 0;
      if (!parse_unsigned(rest.substr(at + 1), 12'000'000, baud))
        return fail("the baud rate must be a positive integer");
      a.baud = static_cast<unsigned>(baud);
      rest = rest.substr(0, at);
    }
    if (rest.empty()) return fail("expected serial:DEVICE[@BAUD]");
    a.kind = BusAddress::Kind::kSerial;
    a.device = rest;
    return a;
  }
  return fail("expected tcp://HOST:PORT or serial:DEVICE[@BAUD]");
}

std::unique_ptr<Transport> make_transport(const BusAddress& address) {
  if (address.kind == BusAddress::Kind::kTcp) return std::make_unique<TcpLink>(address);
  return std::make_unique<SerialLink>(address);
}

}  // namespace dock6d::world::hardware
