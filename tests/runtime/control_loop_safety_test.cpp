// The supervised loop's cross-thread paths, on the real Flexos stack in real time:
// the watchdog thread cutting a hung loop, and a safe stop requested from another
// thread (as the signal watcher does). Also run under ThreadSanitizer.
#include <gtest/gtest.h>
#include <sched.h>

#include <chrono>
#include <cmath>
#include <thread>
#include <vector>

#include "runtime/control_loop.hpp"
#include "runtime/rig_config.hpp"
#include "src/hal/sim/sim_fault.hpp"
#include "tests/devices/flexos_shipped_profile.hpp"

namespace exo {
namespace {

/// A guard against hanging, not a timing check.
constexpr auto kDeadlockGuard = std::chrono::seconds(20);

struct Supervised {
  Supervised() : rig(make_simulated_rig("flexos", 5)) {
    const Status status = rig->configure(shipped_flexos_profile());
    EXPECT_TRUE(status.ok()) << status.message();
    LoopOptions options;
    options.rate_Hz = 1000;
    options.simulated_clock = false;
    options.overrun_policy = OverrunPolicy::kCatchUp;
    options.want_fifo = false;
    options.want_mlock = false;
    options.safety = rig->runtime.safety;
    loop = std::make_unique<ControlLoop>(*rig->device, *rig->hal, rig->params, options);
    loop->want_samples(true);
  }
  void send(LoopCommand command) {
    command.apply_tick = loop->completed();
    EXPECT_TRUE(loop->enqueue(command));
  }
  /// Drains the ring until `done` says so (or the guard expires).
  template <class Done>
  void drain_until(Done done) {
    const auto deadline = std::chrono::steady_clock::now() + kDeadlockGuard;
    Record record;
    while (std::chrono::steady_clock::now() < deadline) {
      while (loop->ring().try_pop(&record)) {
        if (record.kind == RecordKind::kFault) faults.push_back(record.fault);
        if (record.kind == RecordKind::kEvent) events.push_back(record.event);
      }
      if (done()) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ADD_FAILURE() << "guard expired";
  }
  std::unique_ptr<SimulatedRig> rig;
  std::unique_ptr<ControlLoop> loop;
  std::vector<FaultRecord> faults;
  std::vector<EventRecord> events;
};

TEST(ControlLoopSafety, TheWatchdogCutsAHungLoopAndTheLoopLatchesWatchdog) {
  Supervised s;
  s.loop->start();
  LoopCommand hang;
  hang.kind = CommandKind::kSimFault;
  hang.level = static_cast<int>(SimFaultClass::kLoopHang);
  hang.b = 0.5;  // ten watchdog timeouts
  hang.c = NAN;
  s.send(hang);
  s.drain_until([&] { return !s.faults.empty(); });
  ASSERT_FALSE(s.faults.empty());
  EXPECT_EQ(s.faults.front().code, FaultCode::kWatchdog);
  EXPECT_EQ(s.loop->watchdog_trips(), 1u);
  EXPECT_GT(s.loop->watchdog_detect_ns(), 0);
  // The loop then catches up the ticks it missed: overruns of the clock, which on a
  // simulated plant are no fault (it sees every tick), so one clear is enough. The
  // fault record comes from the hung tick; the overruns from the late tick after it.
  s.drain_until([&] { return s.loop->status().overruns > 0; });
  EXPECT_GT(s.loop->status().overruns, 0u);
  LoopCommand clear;
  clear.kind = CommandKind::kClear;
  s.send(clear);
  s.drain_until([&] { return s.loop->status().safety.state == SafetyState::kDisabled; });
  EXPECT_EQ(s.loop->status().safety.state, SafetyState::kDisabled);
  s.loop->stop();
}

TEST(ControlLoopSafety, ASafeStopRequestedFromAnotherThreadIsAppliedAndRecorded) {
  Supervised s;
  s.loop->start();
  std::thread watcher([&] { s.loop->request_safe_stop(true); });
  watcher.join();
  s.drain_until([&] {
    for (const EventRecord& event : s.events)
      if (event.kind == EventKind::kSafeStop) return true;
    return false;
  });
  EXPECT_TRUE(s.faults.empty());
  s.loop->stop();
}

}  // namespace
}  // namespace exo
