#pragma once
/// \file
/// The clocks the control loop runs on: RealTimeClock (absolute CLOCK_MONOTONIC
/// deadlines) and SimulatedClock (--fast: no sleeping, up to a horizon the console
/// sets). The loop is written once against LoopClock:
///
///     clock.start();
///     for (uint64_t tick; clock.wait_next(&tick);) {
///       ...body of tick `tick`, at t = tick × period...
///       clock.tick_done(tick);
///     }
#include <atomic>
#include <cstdint>

#include "runtime/loop_stats.hpp"

namespace exo {

/// Tick source of the control loop, and the console's view of its progress.
class LoopClock {
 public:
  virtual ~LoopClock();

  /// Loop thread, once, before the first wait_next(): tick 0 is due at once.
  /// Real-time safe.
  virtual void start() noexcept = 0;

  /// Loop thread. Waits until the next tick is due and stores its index in `*tick`
  /// (0 first; indices grow by one except over skipped periods). Returns false,
  /// leaving `*tick` alone, once request_stop() was called. Real-time safe.
  virtual bool wait_next(uint64_t* tick) noexcept = 0;

  /// Loop thread, after the body of tick `tick` ran: completed() becomes tick + 1.
  /// Real-time safe.
  void tick_done(uint64_t tick) noexcept;

  /// Any thread. Makes wait_next() return false (a waiting real-time loop sees it
  /// within one period) and wait_until_reached() give up. The loop calls it too when
  /// it ends on its own, so that nobody waits for ticks that will not come.
  /// Real-time safe.
  void request_stop() noexcept;

  /// Any thread. Whether request_stop() was called. Real-time safe.
  bool stop_requested() const noexcept;

  /// Any thread. Ticks before this index are over: their body finished, or their
  /// period was skipped. Real-time safe.
  uint64_t completed() const noexcept;

  /// Any thread. Whether every tick before `tick` is over. Real-time safe.
  bool reached(uint64_t tick) const noexcept;

  /// Console side (any number of threads). Sleeps until reached(`tick`); false if
  /// request_stop() came first. The loop wakes a waiter when it completes the tick
  /// waited for (a futex), so waiting costs no processor. Not real-time.
  bool wait_until_reached(uint64_t tick) const noexcept;

  /// Any thread. Periods skipped because the loop was a whole period or more late.
  /// Real-time safe.
  uint64_t overruns() const noexcept;

  /// Any thread. Most periods skipped at once. Real-time safe.
  uint64_t longest_overrun() const noexcept;

 protected:
  /// Loop thread: `periods` consecutive periods were skipped. Real-time safe.
  void count_overrun(uint64_t periods) noexcept;
  /// After request_stop(): wakes a loop asleep in wait_next(). Real-time safe.
  virtual void wake_loop() noexcept {}

 private:
  /// Wakes every thread in wait_until_reached(). Real-time safe.
  void wake_waiters() const noexcept;

  /// Written by the loop every tick: a cache line of its own, so that the lines the
  /// loop only reads stay in its cache while others read this one.
  alignas(64) std::atomic<uint64_t> completed_{0};
  /// Smallest tick a waiter waits for (UINT64_MAX: none); the loop reads it every tick
  /// and wakes the waiters once it has completed that tick.
  alignas(64) mutable std::atomic<uint64_t> wanted_{UINT64_MAX};
  /// Futex word of wait_until_reached(): changes at every wake-up.
  mutable std::atomic<uint32_t> reached_events_{0};
  /// Waiters asleep on reached_events_ (the loop makes no system call without one).
  mutable std::atomic<uint32_t> sleepers_{0};
  std::atomic<bool> stop_{false};
  alignas(64) std::atomic<uint64_t> overruns_{0};
  std::atomic<uint64_t> longest_overrun_{0};
};

/// Where RealTimeClock reads the time and sleeps; replaced by a scripted source in
/// tests.
class TimeSource {
 public:
  virtual ~TimeSource();
  /// Monotonic time, ns. Real-time safe.
  virtual int64_t now_ns() noexcept = 0;
  /// Returns once now_ns() >= `deadline_ns`, at once if it has passed. Real-time safe.
  virtual void sleep_until_ns(int64_t deadline_ns) noexcept = 0;
};

/// CLOCK_MONOTONIC, sleeping with clock_nanosleep(TIMER_ABSTIME) (never a relative
/// sleep). One instance for the process.
TimeSource& monotonic_time() noexcept;

/// Fixed-period clock on absolute deadlines: tick k is due at start + k × period.
///
/// Overruns are handled like cyclictest's skip-missed-periods policy: when the loop
/// wakes a whole period or more after the due tick's deadline, the deadlines that
/// passed by a period or more are skipped and counted as overruns, and the loop runs
/// the tick whose deadline passed less than a period ago, at once. The tick index
/// therefore always equals the number of whole periods elapsed since start(), so
/// t = tick × period holds as on the simulated clock. A tick less than a period late
/// runs at once and is not an overrun. The wake-up latency of every wake-up (time of
/// waking minus the deadline slept until, before any skipping: what cyclictest
/// records) goes to latency().
///
/// With OverrunPolicy::kCatchUp (a simulated plant paced in real time) no period is
/// skipped: a late loop runs the missed ticks back to back until it is on time again,
/// so simulated time never loses a tick and the run stays identical to --fast. Every
/// tick that starts a whole period or more after its deadline counts as an overrun.
enum class OverrunPolicy { kSkip, kCatchUp };

class RealTimeClock final : public LoopClock {
 public:
  /// Not real-time. Throws std::invalid_argument unless `period_ns` > 0. `time` must
  /// outlive the clock.
  explicit RealTimeClock(int64_t period_ns, TimeSource& time = monotonic_time(),
                         OverrunPolicy policy = OverrunPolicy::kSkip);

  void start() noexcept override;
  bool wait_next(uint64_t* tick) noexcept override;

  /// Period, ns. Any thread. Real-time safe.
  int64_t period_ns() const noexcept { return period_ns_; }

  /// Wake-up latencies so far, ns. Any thread (see LatencyHistogram).
  const LatencyHistogram& latency() const noexcept { return latency_; }

 private:
  const int64_t period_ns_;
  TimeSource& time_;
  const OverrunPolicy policy_;
  int64_t deadline_ns_ = 0;  ///< deadline of next_tick_
  uint64_t next_tick_ = 0;
  LatencyHistogram latency_;
};

/// Clock for --fast: ticks follow each other without sleeping, but only ticks below
/// the horizon run; at the horizon the loop spins briefly, then sleeps (a futex; no
/// locks, no allocation) until the console raises it or stops the loop.
class SimulatedClock final : public LoopClock {
 public:
  void start() noexcept override;
  bool wait_next(uint64_t* tick) noexcept override;

  /// Console side. Lets the loop run every tick below `tick` (it starts at 0), and
  /// wakes it if it sleeps. Lowering it does not undo ticks already run. Real-time safe.
  void set_horizon(uint64_t tick) noexcept;

  /// Any thread. The current horizon. Real-time safe.
  uint64_t horizon() const noexcept;

 private:
  void wake_loop() noexcept override;

  /// Read by the loop every tick, written by the console at each horizon.
  alignas(64) std::atomic<uint64_t> horizon_{0};
  /// Futex word the loop sleeps on at the horizon: changes at every set_horizon().
  std::atomic<uint32_t> horizon_events_{0};
  std::atomic<bool> loop_asleep_{false};
  uint64_t next_tick_ = 0;
};

}  // namespace exo
