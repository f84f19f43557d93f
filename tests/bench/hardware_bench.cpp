// The hardware path's costs against the control period the skills need
// (the dock mission ticks at 20 ms; the camera runs at 15 fps): the module
// bus's command round trip and sustained command rate over TCP loopback
// against the emulator's bus (EmulatedBus on the ODE world, served on its
// own thread), and a camera frame's latency through the MJPEG path
// (cv::imencode -> HTTP on loopback -> cv::VideoCapture/FFMPEG decode).
// Figures: docs/performance.md ("Hardware path").
//
//   build/tests/hardware_bench --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <atomic>
#include <chrono>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <thread>

#include "app/emulator/emulated_bus.hpp"
#include "app/emulator/mjpeg_server.hpp"
#include "world/hardware/bus_protocol.hpp"
#include "world/hardware/transport.hpp"
#include "world/sim/sim_world.hpp"

namespace {

using namespace dock6d;
namespace bus = world::hardware::bus;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The emulator's bus on the default world, polled on its own thread with
// the wall clock as its time (telemetry at 100 Hz), as `dock6d emulate` does.
class BusServer {
 public:
  BusServer()
      : world_(world::sim::SimWorld::create(
            world::sim::load_world_options(world::sim::default_world_path()))),
        bus_(*world_, 0, {}) {
    thread_ = std::thread([this] {
      const auto t0 = Clock::now();
      while (!stop_.load()) {
        bus_.poll(seconds_since(t0));
        std::this_thread::sleep_for(std::chrono::microseconds(50));
      }
    });
  }
  ~BusServer() {
    stop_.store(true);
    thread_.join();
  }
  std::uint16_t port() const { return bus_.port(); }
  std::uint64_t frames_in() const { return bus_.stats().frames_in; }

 private:
  std::unique_ptr<world::sim::SimWorld> world_;
  tools::emulator::EmulatedBus bus_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
};

std::unique_ptr<world::hardware::Transport> connect(std::uint16_t port) {
  auto link = world::hardware::make_transport(
      {world::hardware::BusAddress::Kind::kTcp, "127.0.0.1", port, "", 0});
  std::string why;
  if (!link->connect(1.0, &why)) return nullptr;
  return link;
}

// Heartbeat -> HeartbeatReply: encode, TCP write, the emulator's read,
// decode and answer, TCP back, decode. The telemetry stream shares the link.
void BM_BusRoundTrip(benchmark::State& state) {
  BusServer server;
  auto link = connect(server.port());
  if (!link) return state.SkipWithError("no connection");
  bus::FrameReader reader;
  std::uint16_t seq = 0;
  std::uint32_t token = 0;
  std::uint8_t buf[4096];
  double worst_s = 0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    link->write_all(bus::encode_message(bus::kBroadcastId, ++seq, bus::Heartbeat{++token, 0}), 0.1);
    bool back = false;
    for (int i = 0; i < 1000 && !back; ++i) {
      const std::size_t n = link->read_some(buf, 0.01);
      reader.feed(std::span(buf, n), [&](const bus::Frame&, const bus::Message& m) {
        if (const auto* r = std::get_if<bus::HeartbeatReply>(&m)) back = back || r->token == token;
      });
    }
    if (!back) return state.SkipWithError("no reply");
    worst_s = std::max(worst_s, seconds_since(t0));
  }
  state.counters["worst_ms"] = worst_s * 1000;
  state.counters["bad_frames"] = static_cast<double>(reader.counters().bad_frames());
}
BENCHMARK(BM_BusRoundTrip)->Unit(benchmark::kMicrosecond)->UseRealTime()->Iterations(2000);

// One control tick's commands as the hardware robot sends them (joint
// targets to both arm modules, the wheel speed), written back to back:
// ticks per second the link and the emulator sustain.
void BM_BusCommandRate(benchmark::State& state) {
  BusServer server;
  auto link = connect(server.port());
  if (!link) return state.SkipWithError("no connection");
  std::uint16_t seq = 0;
  std::uint8_t buf[65536];
  std::uint64_t frames = 0;
  bus::JointTargets t{{{0.1, 1.0}, {0.2, 1.0}, {0.3, 1.0}}};
  for (auto _ : state) {
    std::vector<std::uint8_t> tick = bus::encode_message(2, ++seq, t);
    const auto b = bus::encode_message(3, ++seq, t);
    const auto w = bus::encode_message(1, ++seq, bus::WheelSpeed{10});
    tick.insert(tick.end(), b.begin(), b.end());
    tick.insert(tick.end(), w.begin(), w.end());
    if (!link->write_all(tick, 0.5)) return state.SkipWithError("write failed");
    frames += 3;
    link->read_some(buf, 0.0);  // keep the telemetry from backing up
  }
  // Wait (bounded) for the emulator to have handled them all.
  const auto t0 = Clock::now();
  while (server.frames_in() < frames && seconds_since(t0) < 5) link->read_some(buf, 0.001);
  state.counters["ticks_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["handled_fraction"] =
      static_cast<double>(server.frames_in()) / static_cast<double>(frames);
}
BENCHMARK(BM_BusCommandRate)->Unit(benchmark::kMicrosecond)->UseRealTime()->Iterations(20000);

// A frame's latency through the MJPEG path at the camera's 15 fps: from
// publish (encode) to decoded by VideoCapture. Each frame's number is
// written into its pixels; the publisher runs on its own thread, as the
// emulator's world does.
void BM_CameraFrameLatency(benchmark::State& state) {
  tools::emulator::MjpegServer server(0);
  constexpr int kFrames = 4096;
  std::vector<std::atomic<double>> published_s(kFrames);
  const auto t0 = Clock::now();
  std::atomic<bool> stop{false};
  std::thread publisher([&] {
    cv::Mat image(480, 640, CV_8UC3, cv::Scalar(40, 40, 40));
    for (int id = 1; id < kFrames && !stop.load(); ++id) {
      // The number in 8 blocks of 64x64 px, one bit each (black or white).
      for (int bit = 0; bit < 12; ++bit)
        cv::rectangle(
            image, {64 * (bit % 8), 64 * (bit / 8)}, {64 * (bit % 8) + 63, 64 * (bit / 8) + 63},
            (id >> bit) & 1 ? cv::Scalar(255, 255, 255) : cv::Scalar(0, 0, 0), cv::FILLED);
      published_s[id].store(seconds_since(t0));
      server.publish(image);
      std::this_thread::sleep_for(std::chrono::microseconds(66'667));
    }
  });
  cv::VideoCapture cap;
  const bool opened =
      cap.open(server.url(), cv::CAP_FFMPEG,
               {cv::CAP_PROP_OPEN_TIMEOUT_MSEC, 3000, cv::CAP_PROP_READ_TIMEOUT_MSEC, 3000});
  if (!opened) {
    stop.store(true);
    publisher.join();
    return state.SkipWithError("VideoCapture cannot open the stream");
  }
  cv::Mat got;
  double worst_s = 0, sum_s = 0;
  std::int64_t n = 0;
  for (auto _ : state) {
    if (!cap.read(got)) {
      stop.store(true);
      publisher.join();
      return state.SkipWithError("no frame");
    }
    const double arrived = seconds_since(t0);
    int id = 0;
    for (int bit = 0; bit < 12; ++bit)
      if (got.at<cv::Vec3b>(64 * (bit / 8) + 32, 64 * (bit % 8) + 32)[0] > 127) id |= 1 << bit;
    if (id <= 0 || id >= kFrames) continue;
    const double latency = arrived - published_s[id].load();
    worst_s = std::max(worst_s, latency);
    sum_s += latency;
    ++n;
  }
  stop.store(true);
  publisher.join();
  state.counters["mean_latency_ms"] = n ? 1000 * sum_s / n : -1;
  state.counters["worst_latency_ms"] = worst_s * 1000;
}
BENCHMARK(BM_CameraFrameLatency)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(150);

}  // namespace
