// A TCP server on 127.0.0.1 for one client at a time, on a thread of its
// own: it accepts a connection, hands it to the session, and accepts the
// next one when the session returns, until it is stopped. The emulator's
// camera stream (mjpeg_server.hpp) serves this way, and so does the tests'
// scripted module bus.
//
//   LoopbackServer server(0);  // a free port
//   server.start([&](asio::ip::tcp::socket& s) { ... until server.stopping() },
//                std::chrono::milliseconds(5));
//   ... server.port() ...
//   server.stop();  // before what the session uses goes
#pragma once

#include <asio.hpp>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <thread>

namespace dock6d::tools::emulator {

class LoopbackServer {
 public:
  using Session = std::function<void(asio::ip::tcp::socket&)>;

  // Listens on 127.0.0.1:port (0: a free port). Throws std::system_error
  // when it cannot.
  explicit LoopbackServer(std::uint16_t port)
      : acceptor_(io_, {asio::ip::make_address("127.0.0.1"), port}),
        port_(acceptor_.local_endpoint().port()) {
    acceptor_.non_blocking(true);
  }
  ~LoopbackServer() { stop(); }
  LoopbackServer(const LoopbackServer&) = delete;
  LoopbackServer& operator=(const LoopbackServer&) = delete;

  std::uint16_t port() const { return port_; }

  // Serves: `session` for each client in turn (the socket blocking), looking
  // for the next client every `poll` while there is none.
  void start(Session session, std::chrono::milliseconds poll) {
    thread_ = std::thread([this, session = std::move(session), poll] {
      while (!stopping()) {
        asio::ip::tcp::socket s(io_);
        std::error_code ec;
        acceptor_.accept(s, ec);
        if (ec) {
          std::this_thread::sleep_for(poll);
          continue;
        }
        session(s);
      }
    });
  }
  // What a session watches: stop() was asked for.
  bool stopping() const { return stop_.load(); }
  // Asks the session to end and waits for the thread (again: nothing).
  void stop() {
    stop_.store(true);
    if (thread_.joinable()) thread_.join();
  }
  // stopping() turns true; the thread is left to end (then stop()).
  void request_stop() { stop_.store(true); }

 private:
  asio::io_context io_;
  asio::ip::tcp::acceptor acceptor_;
  std::uint16_t port_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
};

}  // namespace dock6d::tools::emulator
