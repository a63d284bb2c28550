#pragma once
/// \file
/// The loop watchdog: a thread outside the control loop that cuts the torque through
/// Hal::emergency_stop() when the loop has been busy in one tick for longer than its
/// timeout: wall time (CLOCK_MONOTONIC) in real time; on the simulated clock (--fast)
/// the loop thread's own CPU time (watch_cpu_time_of_this_thread()), since there a
/// loop descheduled by a loaded machine only runs slower and hangs nothing. The loop beats the heartbeat at the start
/// of every tick and while it waits for the telemetry writer, and says when it is
/// idle between ticks (waiting for its period, or in --fast for the console's
/// horizon), which is not a hang. Once tripped it stays tripped until rearm(): the
/// loop latches the `watchdog` fault from the frame's emergency_stopped flag, and
/// `clear` releases the backend and rearms.
#include <atomic>
#include <cstdint>
#include <thread>

#include <time.h>

#include "src/hal/hal.hpp"

namespace exo {

class Watchdog {
 public:
  /// `timeout_s`: longest tick, wall time; the thread looks every timeout / 5.
  /// Not real-time.
  Watchdog(Hal& hal, double timeout_s);
  ~Watchdog();
  Watchdog(const Watchdog&) = delete;
  Watchdog& operator=(const Watchdog&) = delete;

  /// Starts and stops the watching thread. Not real-time.
  void start();
  void stop();

  /// Loop side (one thread): a tick began, or the loop is making progress. A load and
  /// a store, no locked read-modify-write: only the loop writes the heartbeat.
  /// Real-time safe.
  void beat() noexcept {
    heartbeat_.store(heartbeat_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  }
  /// Loop side: idle between ticks (true) or busy in one (false). Real-time safe.
  void set_idle(bool idle) noexcept { idle_.store(idle, std::memory_order_release); }
  /// Loop side, before the first tick: measure the calling thread's CPU time instead
  /// of wall time. Not real-time (once, at start).
  void watch_cpu_time_of_this_thread() noexcept;
  /// Loop side: after `clear`, the watchdog may trip again. Real-time safe.
  void rearm() noexcept { tripped_.store(false, std::memory_order_release); }

  /// Times it cut the torque since start. Thread-safe.
  uint64_t trips() const noexcept { return trips_.load(std::memory_order_acquire); }
  /// Time (of the clock it watches) from the last heartbeat to the latest cut, ns (0
  /// before any). Thread-safe.
  int64_t last_detect_ns() const noexcept { return last_detect_ns_.load(std::memory_order_acquire); }

 private:
  void run() noexcept;

  Hal& hal_;
  int64_t timeout_ns_;
  std::atomic<uint64_t> heartbeat_{0};
  std::atomic<bool> idle_{true};
  std::atomic<clockid_t> clock_{CLOCK_MONOTONIC};  ///< what "time" is
  std::atomic<bool> tripped_{false};
  std::atomic<bool> stop_{false};
  std::atomic<uint64_t> trips_{0};
  std::atomic<int64_t> last_detect_ns_{0};
  std::thread thread_;
};

}  // namespace exo
