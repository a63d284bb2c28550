#include "runtime/watchdog.hpp"

#include <pthread.h>
#include <time.h>

#include <chrono>
#include <cmath>

#include "runtime/rt_setup.hpp"

namespace exo {
namespace {

/// The watching thread looks this many times per timeout.
constexpr int64_t kLooksPerTimeout = 5;

int64_t now_ns(clockid_t clock) {
  timespec now{};
  clock_gettime(clock, &now);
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

void Watchdog::watch_cpu_time_of_this_thread() noexcept {
  clockid_t cpu_clock{};
  if (pthread_getcpuclockid(pthread_self(), &cpu_clock) == 0) clock_.store(cpu_clock, std::memory_order_release);
}

void Watchdog::run() noexcept {
  name_this_thread(kWatchdogThreadName);
  const auto look = std::chrono::nanoseconds(timeout_ns_ / kLooksPerTimeout);
  clockid_t clock = clock_.load(std::memory_order_acquire);
  uint64_t seen = heartbeat_.load(std::memory_order_relaxed);
  int64_t seen_at_ns = now_ns(clock);
  while (!stop_.load(std::memory_order_acquire)) {
    std::this_thread::sleep_for(look);
    const uint64_t beat = heartbeat_.load(std::memory_order_relaxed);
    const clockid_t wanted = clock_.load(std::memory_order_acquire);
    const bool clock_changed = wanted != clock;
    clock = wanted;
    const int64_t now = now_ns(clock);
    if (beat != seen || clock_changed || idle_.load(std::memory_order_acquire)) {
      seen = beat;
      seen_at_ns = now;
      continue;
    }
    if (now - seen_at_ns > timeout_ns_ && !tripped_.load(std::memory_order_acquire)) {
      hal_.emergency_stop();
      tripped_.store(true, std::memory_order_release);
      last_detect_ns_.store(now - seen_at_ns, std::memory_order_release);
      trips_.fetch_add(1, std::memory_order_acq_rel);
    }
  }
}

}  // namespace exo
