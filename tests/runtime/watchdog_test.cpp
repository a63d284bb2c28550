// The loop watchdog on its own, with a fake backend. The durations are generous
// margins around the timeout (a loop stuck 20 timeouts long, or beating every
// millisecond); the tests check what the watchdog does, not how fast.
#include "runtime/watchdog.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "tests/commands/fake_rig.hpp"

namespace exo {
namespace {

constexpr double kTimeout_s = 0.05;
constexpr auto kStuck = std::chrono::milliseconds(1000);  // 20 timeouts
constexpr auto kBeatEvery = std::chrono::milliseconds(1);

TEST(Watchdog, ALoopStuckInATickCutsTheTorqueOnce) {
  FakeHal hal;
  Watchdog watchdog(hal, kTimeout_s);
  watchdog.start();
  watchdog.set_idle(false);
  watchdog.beat();
  std::this_thread::sleep_for(kStuck);
  watchdog.stop();
  EXPECT_EQ(hal.emergency_stops.load(), 1);  // latched: one cut, not one per look
  EXPECT_EQ(watchdog.trips(), 1u);
  EXPECT_GT(watchdog.last_detect_ns(), static_cast<int64_t>(kTimeout_s * 1e9));
}

TEST(Watchdog, ALoopThatBeatsIsLeftAlone) {
  FakeHal hal;
  Watchdog watchdog(hal, kTimeout_s);
  watchdog.start();
  watchdog.set_idle(false);
  const auto end = std::chrono::steady_clock::now() + kStuck;
  while (std::chrono::steady_clock::now() < end) {
    watchdog.beat();
    std::this_thread::sleep_for(kBeatEvery);
  }
  watchdog.stop();
  EXPECT_EQ(hal.emergency_stops.load(), 0);
}

TEST(Watchdog, AnIdleLoopIsNotAHang) {
  FakeHal hal;
  Watchdog watchdog(hal, kTimeout_s);
  watchdog.start();
  watchdog.set_idle(true);  // e.g. --fast waiting for the console's horizon
  std::this_thread::sleep_for(kStuck);
  watchdog.stop();
  EXPECT_EQ(hal.emergency_stops.load(), 0);
}

TEST(Watchdog, OnCpuTimeASleepingLoopIsNotStuckButASpinningOneIs) {
  // --fast: the loop's own CPU time counts, not the machine's wall time.
  FakeHal hal;
  Watchdog watchdog(hal, kTimeout_s);
  watchdog.start();
  std::thread loop([&] {
    watchdog.watch_cpu_time_of_this_thread();
    watchdog.set_idle(false);
    watchdog.beat();
    std::this_thread::sleep_for(kStuck);  // descheduled, as on a loaded machine: no CPU time
    const int cuts_while_sleeping = hal.emergency_stops.load();
    EXPECT_EQ(cuts_while_sleeping, 0);
    const auto end = std::chrono::steady_clock::now() + kStuck;  // busy in one tick
    while (std::chrono::steady_clock::now() < end) {
    }
  });
  loop.join();
  watchdog.stop();
  EXPECT_EQ(hal.emergency_stops.load(), 1);
  EXPECT_GT(watchdog.last_detect_ns(), static_cast<int64_t>(kTimeout_s * 1e9));
}

TEST(Watchdog, AfterRearmItCutsAgain) {
  FakeHal hal;
  Watchdog watchdog(hal, kTimeout_s);
  watchdog.start();
  watchdog.set_idle(false);
  std::this_thread::sleep_for(kStuck);
  watchdog.rearm();
  watchdog.beat();
  std::this_thread::sleep_for(kStuck);
  watchdog.stop();
  EXPECT_EQ(hal.emergency_stops.load(), 2);
}

}  // namespace
}  // namespace exo
