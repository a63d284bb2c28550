#include "runtime/periodic_clock.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace exo {
namespace {

constexpr int64_t kPeriod_ns = 1'000'000;
constexpr int64_t kOrigin_ns = 5'000'000'000;

/// Scripted time: sleeping jumps to the deadline (if it is ahead) plus a fixed
/// wake-up delay; the test advances time by hand to play the loop body.
class FakeTime final : public TimeSource {
 public:
  explicit FakeTime(int64_t wake_delay_ns) : wake_delay_ns_(wake_delay_ns) {}
  int64_t now_ns() noexcept override { return now_ns_; }
  void sleep_until_ns(int64_t deadline_ns) noexcept override {
    sleeps_ns.push_back(deadline_ns);
    now_ns_ = (deadline_ns > now_ns_ ? deadline_ns : now_ns_) + wake_delay_ns_;
  }
  void advance(int64_t ns) { now_ns_ += ns; }

  std::vector<int64_t> sleeps_ns;  ///< deadlines asked for, in order

 private:
  int64_t now_ns_ = kOrigin_ns;
  const int64_t wake_delay_ns_;
};

TEST(RealTimeClock, RejectsANonPositivePeriod) {
  FakeTime time(0);
  EXPECT_THROW(RealTimeClock(0, time), std::invalid_argument);
  EXPECT_THROW(RealTimeClock(-5, time), std::invalid_argument);
}

TEST(RealTimeClock, OnTimeTicksAreConsecutiveOnAbsoluteDeadlines) {
  constexpr int64_t kWakeDelay_ns = 20'000;
  FakeTime time(kWakeDelay_ns);
  RealTimeClock clock(kPeriod_ns, time);
  clock.start();
  for (uint64_t expected = 0; expected < 5; ++expected) {
    uint64_t tick = 99;
    ASSERT_TRUE(clock.wait_next(&tick));
    EXPECT_EQ(tick, expected);
    time.advance(100'000);  // the body
    clock.tick_done(tick);
    EXPECT_EQ(clock.completed(), expected + 1);
  }
  ASSERT_EQ(time.sleeps_ns.size(), 5u);
  for (size_t k = 0; k < time.sleeps_ns.size(); ++k) {
    EXPECT_EQ(time.sleeps_ns[k], kOrigin_ns + static_cast<int64_t>(k) * kPeriod_ns) << k;
  }
  EXPECT_EQ(clock.overruns(), 0u);
  EXPECT_EQ(clock.latency().count(), 5u);
  EXPECT_EQ(clock.latency().max_ns(), kWakeDelay_ns);
  EXPECT_EQ(clock.latency().min_ns(), kWakeDelay_ns);
}

TEST(RealTimeClock, SkipsPeriodsMissedByAWholePeriodAndKeepsTickEqualToElapsedPeriods) {
  struct Case {
    std::string name;
    std::vector<int64_t> body_ns;         ///< how long each tick's body takes
    std::vector<uint64_t> ticks;          ///< ticks wait_next() gives, in order
    uint64_t overruns;
    uint64_t longest_overrun;
    int64_t max_latency_ns;               ///< the whole lateness, before skipping (as cyclictest)
  };
  const int64_t p = kPeriod_ns;
  const std::vector<Case> cases = {
      {"bodies within the period", {p / 2, p / 2, p / 2}, {0, 1, 2}, 0, 0, 0},
      {"late by less than a period runs at once", {p + p / 2, p / 2, p / 2}, {0, 1, 2}, 0, 0,
       p / 2},
      {"late by exactly a period skips one", {2 * p, p / 2, p / 2}, {0, 2, 3}, 1, 1, p},
      {"late by three and a half periods skips three", {4 * p + p / 2, p / 4, p / 4},
       {0, 4, 5}, 3, 3, 3 * p + p / 2},
      {"two bursts count in total and the longest is kept", {3 * p, p / 4, 2 * p, p / 4},
       {0, 3, 4, 6}, 3, 2, 2 * p},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    FakeTime time(0);
    RealTimeClock clock(kPeriod_ns, time);
    clock.start();
    std::vector<uint64_t> ticks;
    for (const int64_t body_ns : c.body_ns) {
      uint64_t tick = 0;
      ASSERT_TRUE(clock.wait_next(&tick));
      EXPECT_EQ(tick, static_cast<uint64_t>((time.now_ns() - kOrigin_ns) / kPeriod_ns));
      ticks.push_back(tick);
      time.advance(body_ns);
      clock.tick_done(tick);
    }
    EXPECT_EQ(ticks, c.ticks);
    EXPECT_EQ(clock.overruns(), c.overruns);
    EXPECT_EQ(clock.longest_overrun(), c.longest_overrun);
    EXPECT_EQ(clock.completed(), c.ticks.back() + 1);
    EXPECT_EQ(clock.latency().count(), c.ticks.size());
    EXPECT_EQ(clock.latency().max_ns(), c.max_latency_ns);
  }
}

TEST(RealTimeClock, CatchUpRunsEveryTickAndCountsTheLateOnesAsOverruns) {
  const int64_t p = kPeriod_ns;
  FakeTime time(0);
  RealTimeClock clock(kPeriod_ns, time, OverrunPolicy::kCatchUp);
  clock.start();
  // Tick 0 takes three and a half periods; the next ticks are short, so the loop
  // runs ticks 1, 2 and 3 late (1 and 2 by a whole period or more) and is on time
  // again from tick 4.
  const std::vector<int64_t> body_ns = {3 * p + p / 2, p / 10, p / 10, p / 10, p / 10, p / 10};
  std::vector<uint64_t> ticks;
  for (const int64_t body : body_ns) {
    uint64_t tick = 0;
    ASSERT_TRUE(clock.wait_next(&tick));
    ticks.push_back(tick);
    time.advance(body);
    clock.tick_done(tick);
  }
  EXPECT_EQ(ticks, (std::vector<uint64_t>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(clock.overruns(), 2u);
  EXPECT_EQ(clock.completed(), 6u);
}

TEST(RealTimeClock, WaitNextReturnsFalseOnceStopIsRequested) {
  FakeTime time(0);
  RealTimeClock clock(kPeriod_ns, time);
  clock.start();
  uint64_t tick = 77;
  ASSERT_TRUE(clock.wait_next(&tick));
  clock.tick_done(tick);
  clock.request_stop();
  tick = 77;
  EXPECT_FALSE(clock.wait_next(&tick));
  EXPECT_EQ(tick, 77u);
  EXPECT_TRUE(clock.stop_requested());
  EXPECT_EQ(clock.completed(), 1u);
}

TEST(RealTimeClock, AdvancesAndCountsOnTheMonotonicClock) {
  RealTimeClock clock(kPeriod_ns);
  clock.start();
  std::vector<uint64_t> ticks;
  for (int i = 0; i < 5; ++i) {
    uint64_t tick = 0;
    ASSERT_TRUE(clock.wait_next(&tick));
    ticks.push_back(tick);
    clock.tick_done(tick);
  }
  for (size_t i = 1; i < ticks.size(); ++i) {
    EXPECT_GT(ticks[i], ticks[i - 1]) << i;
  }
  EXPECT_EQ(ticks.back(), 4 + clock.overruns());
  EXPECT_EQ(clock.completed(), ticks.back() + 1);
  EXPECT_EQ(clock.latency().count(), 5u);
}

TEST(RealTimeClock, StopFromAnotherThreadEndsTheLoop) {
  RealTimeClock clock(kPeriod_ns);
  std::atomic<uint64_t> bodies{0};
  std::thread loop([&] {
    clock.start();
    for (uint64_t tick = 0; clock.wait_next(&tick);) {
      bodies.fetch_add(1, std::memory_order_relaxed);
      clock.tick_done(tick);
    }
  });
  EXPECT_TRUE(clock.wait_until_reached(3));
  clock.request_stop();
  loop.join();
  EXPECT_GE(clock.completed(), 3u);
  EXPECT_EQ(bodies.load() + clock.overruns(), clock.completed());
  EXPECT_FALSE(clock.wait_until_reached(clock.completed() + 1));
}

TEST(SimulatedClock, RunsTicksBelowTheHorizonAndReportsCompletion) {
  SimulatedClock clock;
  EXPECT_EQ(clock.horizon(), 0u);
  clock.set_horizon(3);
  EXPECT_EQ(clock.horizon(), 3u);
  clock.start();
  for (uint64_t expected = 0; expected < 3; ++expected) {
    uint64_t tick = 99;
    ASSERT_TRUE(clock.wait_next(&tick));
    EXPECT_EQ(tick, expected);
    EXPECT_FALSE(clock.reached(expected + 1));
    clock.tick_done(tick);
    EXPECT_TRUE(clock.reached(expected + 1));
  }
  EXPECT_EQ(clock.completed(), 3u);
  EXPECT_FALSE(clock.reached(4));
  clock.request_stop();
  uint64_t tick = 99;
  EXPECT_FALSE(clock.wait_next(&tick));
  EXPECT_EQ(tick, 99u);
  EXPECT_TRUE(clock.wait_until_reached(3));
  EXPECT_FALSE(clock.wait_until_reached(4));
  EXPECT_EQ(clock.overruns(), 0u);
}

TEST(SimulatedClock, LoopThreadNeverRunsPastTheHorizonTheConsoleSets) {
  SimulatedClock clock;
  std::atomic<uint64_t> past_horizon{0};
  std::atomic<uint64_t> out_of_sequence{0};
  std::thread loop([&] {
    clock.start();
    uint64_t expected = 0;
    for (uint64_t tick = 0; clock.wait_next(&tick); ++expected) {
      past_horizon.fetch_add(tick >= clock.horizon() ? 1 : 0, std::memory_order_relaxed);
      out_of_sequence.fetch_add(tick != expected ? 1 : 0, std::memory_order_relaxed);
      clock.tick_done(tick);
    }
  });
  for (const uint64_t horizon : {10u, 11u, 500u, 2000u}) {
    SCOPED_TRACE(horizon);
    clock.set_horizon(horizon);
    EXPECT_TRUE(clock.wait_until_reached(horizon));
    EXPECT_EQ(clock.completed(), horizon);
  }
  clock.request_stop();
  loop.join();
  EXPECT_EQ(clock.completed(), 2000u);
  EXPECT_EQ(past_horizon.load(), 0u);
  EXPECT_EQ(out_of_sequence.load(), 0u);
}

TEST(SimulatedClock, StopReachesALoopWaitingForTheHorizon) {
  SimulatedClock clock;
  std::atomic<bool> returned_false{false};
  std::thread loop([&] {
    clock.start();
    uint64_t tick = 0;
    returned_false.store(!clock.wait_next(&tick));
  });
  clock.request_stop();
  loop.join();
  EXPECT_TRUE(returned_false.load());
  EXPECT_EQ(clock.completed(), 0u);
}

}  // namespace
}  // namespace exo
