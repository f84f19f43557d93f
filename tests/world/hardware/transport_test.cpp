// The Asio links: addresses parse or say why, TCP on loopback carries
// bytes both ways, every call returns within its timeout, a closed peer is
// noticed, a refused connection is reported; the serial link on a
// pseudo-terminal.
#include "world/hardware/transport.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <pty.h>
#include <unistd.h>

#include <asio.hpp>
#include <chrono>
#include <thread>

namespace dock6d::world::hardware {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

TEST(BusAddress, ParsesTcpAndSerialAndRejectsTheRest) {
  std::string why;
  auto tcp = parse_bus_address("tcp://127.0.0.1:7001", &why);
  ASSERT_TRUE(tcp) << why;
  EXPECT_EQ(tcp->kind, BusAddress::Kind::kTcp);
  EXPECT_EQ(tcp->host, "127.0.0.1");
  EXPECT_EQ(tcp->port, 7001);
  auto serial = parse_bus_address("serial:/dev/ttyUSB0@57600", &why);
  ASSERT_TRUE(serial) << why;
  EXPECT_EQ(serial->device, "/dev/ttyUSB0");
  EXPECT_EQ(serial->baud, 57600u);
  EXPECT_EQ(parse_bus_address("serial:/dev/ttyUSB0", &why)->baud, 1'000'000u);
  for (const char* bad : {"tcp://127.0.0.1", "tcp://127.0.0.1:0", "tcp://127.0.0.1:99999",
                          "udp://1.2.3.4:5", "serial:", "serial:/dev/x@fast"}) {
    why.clear();
    EXPECT_FALSE(parse_bus_address(bad, &why)) << bad;
    EXPECT_NE(why.find(bad), std::string::npos) << why;
  }
}

TEST(TcpLink, CarriesBytesBothWaysAndTimesOutOnSilence) {
  asio::io_context io;
  asio::ip::tcp::acceptor acceptor(io, {asio::ip::make_address("127.0.0.1"), 0});
  const auto port = acceptor.local_endpoint().port();
  asio::ip::tcp::socket peer(io);
  std::thread server([&] { acceptor.accept(peer); });
  auto link = make_transport({BusAddress::Kind::kTcp, "127.0.0.1", port, "", 0});
  std::string why;
  ASSERT_TRUE(link->connect(1.0, &why)) << why;
  server.join();
  EXPECT_TRUE(link->connected());

  const std::vector<std::uint8_t> hello = {1, 2, 3, 4};
  ASSERT_TRUE(link->write_all(hello, 0.5));
  std::uint8_t got[8] = {};
  EXPECT_EQ(asio::read(peer, asio::buffer(got, 4)), 4u);
  EXPECT_EQ(got[3], 4);
  asio::write(peer, asio::buffer(hello));
  std::uint8_t back[8] = {};
  std::size_t n = 0;
  for (int i = 0; i < 50 && n < 4; ++i) n += link->read_some(std::span(back + n, 8 - n), 0.02);
  EXPECT_EQ(n, 4u);

  // Silence: read_some returns empty at its timeout, and the link stays up.
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(link->read_some(back, 0.05), 0u);
  const double took = seconds_since(t0);
  EXPECT_GE(took, 0.045);
  EXPECT_LT(took, 0.5);
  EXPECT_TRUE(link->connected());

  // The peer closes: the next read notices and the link is down.
  peer.close();
  for (int i = 0; i < 20 && link->connected(); ++i) link->read_some(back, 0.02);
  EXPECT_FALSE(link->connected());
  EXPECT_FALSE(link->write_all(hello, 0.05));
}

TEST(TcpLink, ARefusedConnectionIsReportedQuickly) {
  // A port that was just free and has no listener.
  std::uint16_t port = 0;
  {
    asio::io_context io;
    asio::ip::tcp::acceptor a(io, {asio::ip::make_address("127.0.0.1"), 0});
    port = a.local_endpoint().port();
  }
  auto link = make_transport({BusAddress::Kind::kTcp, "127.0.0.1", port, "", 0});
  std::string why;
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(link->connect(1.0, &why));
  EXPECT_LT(seconds_since(t0), 1.5);
  EXPECT_NE(why.find("cannot connect"), std::string::npos) << why;
  EXPECT_FALSE(link->connected());
}

TEST(SerialLink, ReadsAndWritesAPseudoTerminal) {
  int master = -1, slave = -1;
  char name[128] = {};
  ASSERT_EQ(openpty(&master, &slave, name, nullptr, nullptr), 0);
  auto link = make_transport({BusAddress::Kind::kSerial, "", 0, name, 115200});
  std::string why;
  ASSERT_TRUE(link->connect(0.5, &why)) << why;
  const std::vector<std::uint8_t> out = {0xA5, 0x00, 0xFF, 0x10};
  ASSERT_TRUE(link->write_all(out, 0.5));
  std::uint8_t got[4] = {};
  std::size_t n = 0;
  for (int i = 0; i < 50 && n < 4; ++i) {
    const ssize_t k = ::read(master, got + n, 4 - n);
    if (k > 0) n += static_cast<std::size_t>(k);
  }
  EXPECT_EQ(n, 4u);
  EXPECT_EQ(got[2], 0xFF);
  ASSERT_EQ(::write(master, out.data(), out.size()), 4);
  std::uint8_t back[4] = {};
  n = 0;
  for (int i = 0; i < 50 && n < 4; ++i) n += link->read_some(std::span(back + n, 4 - n), 0.02);
  EXPECT_EQ(n, 4u);
  EXPECT_EQ(back[0], 0xA5);
  link->disconnect();
  ::close(slave);
  ::close(master);
  // A device that does not exist.
  auto none = make_transport({BusAddress::Kind::kSerial, "", 0, "/dev/dock6d-no-such-tty", 9600});
  EXPECT_FALSE(none->connect(0.1, &why));
  EXPECT_NE(why.find("/dev/dock6d-no-such-tty"), std::string::npos);
}

}  // namespace
}  // namespace dock6d::world::hardware
