// The default ODE world stepped in real time on a thread of its own, with
// an emulator (bus, servos) polled between steps, as `dock6d emulate` runs
// them: the world's clock keeps up with the wall clock, 2 ms a step.
//
//   RealTimeWorld rt;
//   EmulatedBus bus(rt.world(), 0, {});
//   rt.start([&] { bus.poll(rt.world().now()); });
//   ...
//   rt.stop();  // before the emulator goes
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <thread>

#include "world/sim/sim_world.hpp"
#include "world/sim/world_options.hpp"

namespace dock6d::testing {

class RealTimeWorld {
 public:
  using Clock = std::chrono::steady_clock;

  RealTimeWorld()
      : t0_(Clock::now()),
        world_(world::sim::SimWorld::create(
            world::sim::load_world_options(world::sim::default_world_path()))) {}
  ~RealTimeWorld() { stop(); }
  RealTimeWorld(const RealTimeWorld&) = delete;
  RealTimeWorld& operator=(const RealTimeWorld&) = delete;

  world::sim::SimWorld& world() { return *world_; }
  // Wall-clock seconds since this was made: the time the world keeps up with.
  double now_s() const { return since(t0_); }
  static double since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
  }
  Clock::time_point t0() const { return t0_; }

  // Starts the thread, calling `poll` before every step (or pause).
  void start(std::function<void()> poll) {
    thread_ = std::thread([this, poll = std::move(poll)] {
      while (!stop_.load()) {
        poll();
        if (world_->now() < now_s())
          world_->wait(0.002);
        else
          std::this_thread::sleep_for(std::chrono::microseconds(200));
      }
    });
  }
  // Stops and joins the thread (again: nothing).
  void stop() {
    stop_.store(true);
    if (thread_.joinable()) thread_.join();
  }

 private:
  Clock::time_point t0_;
  std::unique_ptr<world::sim::SimWorld> world_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
};

}  // namespace dock6d::testing
