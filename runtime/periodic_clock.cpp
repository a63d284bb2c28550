#include "runtime/periodic_clock.hpp"

#include <sched.h>
#include <time.h>

#include <cerrno>
#include <stdexcept>
#include <string>

namespace exo {
namespace {

constexpr int64_t kNsPerSecond = 1'000'000'000;
/// Polls of a wait that only yield the processor before polls start sleeping.
constexpr unsigned kYieldsBeforeSleeping = 100;
/// Sleep between polls once a wait has lasted, ns.
constexpr long kPollSleep_ns = 50'000;

/// One step of a polling wait: yield at first, then sleep briefly so that a long
/// wait does not hold a processor. No locks, no allocation.
void back_off(unsigned* polls) noexcept {
  if (*polls < kYieldsBeforeSleeping) {
    ++*polls;
    sched_yield();
    return;
  }
  const timespec pause{0, kPollSleep_ns};
  nanosleep(&pause, nullptr);
}

class MonotonicTime final : public TimeSource {
 public:
  int64_t now_ns() noexcept override {
    timespec now{};
    clock_gettime(CLOCK_MONOTONIC, &now);
    return static_cast<int64_t>(now.tv_sec) * kNsPerSecond + now.tv_nsec;
  }

  void sleep_until_ns(int64_t deadline_ns) noexcept override {
    const timespec deadline{static_cast<time_t>(deadline_ns / kNsPerSecond),
                            static_cast<long>(deadline_ns % kNsPerSecond)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr) == EINTR) {
    }
  }
};

}  // namespace

LoopClock::~LoopClock() = default;

void LoopClock::tick_done(uint64_t tick) noexcept {
  completed_.store(tick + 1, std::memory_order_release);
}

void LoopClock::request_stop() noexcept { stop_.store(true, std::memory_order_release); }

bool LoopClock::stop_requested() const noexcept { return stop_.load(std::memory_order_acquire); }

uint64_t LoopClock::completed() const noexcept {
  return completed_.load(std::memory_order_acquire);
}

bool LoopClock::reached(uint64_t tick) const noexcept { return completed() >= tick; }

bool LoopClock::wait_until_reached(uint64_t tick) const noexcept {
  for (unsigned polls = 0; !reached(tick); back_off(&polls)) {
    if (stop_requested()) {
      return reached(tick);
    }
  }
  return true;
}

uint64_t LoopClock::overruns() const noexcept { return overruns_.load(std::memory_order_relaxed); }

uint64_t LoopClock::longest_overrun() const noexcept {
  return longest_overrun_.load(std::memory_order_relaxed);
}

void LoopClock::count_overrun(uint64_t periods) noexcept {
  overruns_.store(overruns_.load(std::memory_order_relaxed) + periods, std::memory_order_relaxed);
  if (periods > longest_overrun_.load(std::memory_order_relaxed)) {
    longest_overrun_.store(periods, std::memory_order_relaxed);
  }
}

TimeSource::~TimeSource() = default;

TimeSource& monotonic_time() noexcept {
  static MonotonicTime time;
  return time;
}

RealTimeClock::RealTimeClock(int64_t period_ns, TimeSource& time, OverrunPolicy policy)
    : period_ns_(period_ns), time_(time), policy_(policy) {
  if (period_ns <= 0) {
    throw std::invalid_argument("RealTimeClock: period_ns must be positive, got " +
                                std::to_string(period_ns));
  }
}

void RealTimeClock::start() noexcept {
  deadline_ns_ = time_.now_ns();
  next_tick_ = 0;
}

bool RealTimeClock::wait_next(uint64_t* tick) noexcept {
  if (stop_requested()) {
    return false;
  }
  time_.sleep_until_ns(deadline_ns_);
  const int64_t now_ns = time_.now_ns();
  if (stop_requested()) {
    return false;
  }
  const int64_t late_ns = now_ns - deadline_ns_;
  // The whole lateness against the deadline slept until, as cyclictest records it.
  latency_.record(late_ns);
  if (late_ns >= period_ns_ && policy_ == OverrunPolicy::kCatchUp) {
    count_overrun(1);
  } else if (late_ns >= period_ns_) {
    const int64_t skipped = late_ns / period_ns_;
    next_tick_ += static_cast<uint64_t>(skipped);
    deadline_ns_ += skipped * period_ns_;
    count_overrun(static_cast<uint64_t>(skipped));
  }
  *tick = next_tick_++;
  deadline_ns_ += period_ns_;
  return true;
}

void SimulatedClock::start() noexcept { next_tick_ = 0; }

bool SimulatedClock::wait_next(uint64_t* tick) noexcept {
  for (unsigned polls = 0; !stop_requested(); back_off(&polls)) {
    if (next_tick_ < horizon()) {
      *tick = next_tick_++;
      return true;
    }
  }
  return false;
}

void SimulatedClock::set_horizon(uint64_t tick) noexcept {
  horizon_.store(tick, std::memory_order_release);
}

uint64_t SimulatedClock::horizon() const noexcept {
  return horizon_.load(std::memory_order_acquire);
}

}  // namespace exo
