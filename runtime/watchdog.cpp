#include "runtime/watchdog.hpp"

#include <time.h>

#include <chrono>
#include <cmath>

namespace exo {
namespace {

/// The watching thread looks this many times per timeout.
constexpr int64_t kLooksPerTimeout = 5;

int64_t monotonic_ns() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec;
}

}  // namespace

Watchdog::Watchdog(Hal& hal, double timeout_s)
    : hal_(hal), timeout_ns_(static_cast<int64_t>(std::llround(timeout_s * 1e9))) {}

Watchdog::~Watchdog() { stop(); }

void Watchdog::start() {
  stop_.store(false, std::memory_order_release);
  thread_ = std::thread([this] { run(); });
}

void Watchdog::stop() {
  stop_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
}

void Watchdog::run() noexcept {
  const auto look = std::chrono::nanoseconds(timeout_ns_ / kLooksPerTimeout);
  uint64_t seen = heartbeat_.load(std::memory_order_relaxed);
  int64_t seen_at_ns = monotonic_ns();
  while (!stop_.load(std::memory_order_acquire)) {
    std::this_thread::sleep_for(look);
    const int64_t now_ns = monotonic_ns();
    const uint64_t beat = heartbeat_.load(std::memory_order_relaxed);
    if (beat != seen || idle_.load(std::memory_order_acquire)) {
      seen = beat;
      seen_at_ns = now_ns;
      continue;
    }
    if (now_ns - seen_at_ns > timeout_ns_ && !tripped_.load(std::memory_order_acquire)) {
      hal_.emergency_stop();
      tripped_.store(true, std::memory_order_release);
      last_detect_ns_.store(now_ns - seen_at_ns, std::memory_order_release);
      trips_.fetch_add(1, std::memory_order_acq_rel);
    }
  }
}

}  // namespace exo
