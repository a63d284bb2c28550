#include "runtime/periodic_clock.hpp"

#include <sched.h>
#include <time.h>

#include <cerrno>
#include <stdexcept>
#include <string>

#include "runtime/futex.hpp"

namespace exo {
namespace {

constexpr int64_t kNsPerSecond = 1'000'000'000;
/// Longest sleep of a wait before it looks again on its own: a safety net only (every
/// change it waits for also wakes it).
constexpr int64_t kWaitSafety_ns = 10'000'000;
/// How long a wait polls (yielding the processor) before it sleeps, ns. A wake-up
/// from a futex takes tens to hundreds of microseconds on a virtual machine, while in
/// --fast the console and the loop hand over every second of session time (about a
/// millisecond of wall time or less) and answer each other within microseconds.
constexpr int64_t kSpinBeforeSleeping_ns = 100'000;
/// Polls between two looks at the clock while spinning.
constexpr unsigned kPollsPerClockRead = 16;

int64_t monotonic_ns() noexcept {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<int64_t>(now.tv_sec) * kNsPerSecond + now.tv_nsec;
}

/// Polls `ready`, yielding the processor in between, for kSpinBeforeSleeping_ns at
/// most; whether it became true. What it polls should be a word the other side
/// writes only when it has news, not every tick. No locks, no allocation.
template <class Ready>
bool spin_until(Ready&& ready) noexcept {
  const int64_t start_ns = monotonic_ns();
  for (unsigned polls = 1;; ++polls) {
    if (ready()) return true;
    if (polls % kPollsPerClockRead == 0 && monotonic_ns() - start_ns > kSpinBeforeSleeping_ns) return false;
    sched_yield();
  }
}

class MonotonicTime final : public TimeSource {
 public:
  int64_t now_ns() noexcept override { return monotonic_ns(); }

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
  // Sequentially consistent, both: a waiter stores wanted_ and then loads completed_,
  // the loop stores completed_ and then loads wanted_, so one of them sees the other
  // and no wake-up is lost.
  completed_.store(tick + 1, std::memory_order_seq_cst);
  if (tick + 1 >= wanted_.load(std::memory_order_seq_cst)) wake_waiters();
}

void LoopClock::wake_waiters() const noexcept {
  // A waiter whose wish this clears was woken too: it looks and registers again.
  wanted_.store(UINT64_MAX, std::memory_order_seq_cst);
  reached_events_.fetch_add(1, std::memory_order_seq_cst);
  // A waiter counts itself before it sleeps on the word's old value, so either this
  // sees it or its sleep sees the new value and returns at once.
  if (sleepers_.load(std::memory_order_seq_cst) != 0) futex_wake_all(reached_events_);
}

void LoopClock::request_stop() noexcept {
  stop_.store(true, std::memory_order_seq_cst);
  wake_waiters();
  wake_loop();
}

bool LoopClock::stop_requested() const noexcept { return stop_.load(std::memory_order_acquire); }

uint64_t LoopClock::completed() const noexcept {
  return completed_.load(std::memory_order_acquire);
}

bool LoopClock::reached(uint64_t tick) const noexcept { return completed() >= tick; }

bool LoopClock::wait_until_reached(uint64_t tick) const noexcept {
  while (!reached(tick)) {
    if (stop_requested()) return reached(tick);
    const uint32_t events = reached_events_.load(std::memory_order_seq_cst);
    // Register the wish: the smallest of all waiters' (the loop wakes everyone there,
    // and whoever waits for more registers again).
    uint64_t wanted = wanted_.load(std::memory_order_seq_cst);
    while (tick < wanted && !wanted_.compare_exchange_weak(wanted, tick, std::memory_order_seq_cst)) {
    }
    if (reached(tick) || stop_requested()) continue;
    // The event word changes only at a wake-up: polling it costs the loop nothing.
    const auto woken = [&]() noexcept {
      return reached_events_.load(std::memory_order_acquire) != events || stop_requested();
    };
    if (spin_until(woken)) continue;
    sleepers_.fetch_add(1, std::memory_order_seq_cst);
    futex_wait(reached_events_, events, kWaitSafety_ns);
    sleepers_.fetch_sub(1, std::memory_order_relaxed);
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
  bool spun = false;
  while (!stop_requested()) {
    if (next_tick_ < horizon()) {
      *tick = next_tick_++;
      return true;
    }
    if (!spun) {
      spun = true;
      spin_until([this]() noexcept { return next_tick_ < horizon() || stop_requested(); });
      continue;
    }
    // As in wait_until_reached(): the loop stores loop_asleep_ and then loads the
    // horizon, the console stores the horizon and then loads loop_asleep_.
    const uint32_t events = horizon_events_.load(std::memory_order_seq_cst);
    loop_asleep_.store(true, std::memory_order_seq_cst);
    if (next_tick_ >= horizon() && !stop_requested()) futex_wait(horizon_events_, events, kWaitSafety_ns);
    loop_asleep_.store(false, std::memory_order_relaxed);
  }
  return false;
}

void SimulatedClock::set_horizon(uint64_t tick) noexcept {
  horizon_.store(tick, std::memory_order_seq_cst);
  wake_loop();
}

void SimulatedClock::wake_loop() noexcept {
  horizon_events_.fetch_add(1, std::memory_order_seq_cst);
  if (loop_asleep_.load(std::memory_order_seq_cst)) futex_wake_all(horizon_events_);
}

uint64_t SimulatedClock::horizon() const noexcept {
  return horizon_.load(std::memory_order_acquire);
}

}  // namespace exo
