// Timing detectors: overrun bursts (the clock's overruns plus the frame's missed bus
// cycles, within a window) and the watchdog's emergency stop.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>

#include "tests/safety/supervisor_rig.hpp"

namespace exo {
namespace {

TEST(SupervisorTiming, BurstCountOverrunsWithinTheWindowLatchOverrunBurstWithTheirCount) {
  const SafetyConfig config = flexos_safety();
  const int burst = static_cast<int>(config.overrun_burst_count);
  SupervisorRig rig(config);
  const ActuatorCommand command = torque_command(2.0, 2.0);
  rig.run_flexos(10, command);
  for (int overrun = 1; overrun <= burst; ++overrun) {
    ++rig.clock_overruns;
    const uint64_t tick = rig.tick;
    const ActuatorCommand out = rig.step(flexos_frame(rig.tick), command);
    if (overrun < burst) {
      ASSERT_EQ(rig.supervisor.status().fault_count, 0) << overrun;
      EXPECT_EQ(out.arm[0].motor_torque_Nm, 2.0);
      rig.run_flexos(49, command);  // one overrun every 50 ms: all within the 1 s window
    } else {
      EXPECT_TRUE(is_sto(out));
      const FaultRecord fault = rig.only_fault();
      EXPECT_EQ(fault.code, FaultCode::kOverrunBurst);
      EXPECT_EQ(fault.source, FaultSource::kLoop);
      EXPECT_EQ(fault.tick, tick);
      EXPECT_EQ(fault.value, burst);
    }
  }
}

TEST(SupervisorTiming, OverrunsSpreadWiderThanTheWindowNeverLatch) {
  const SafetyConfig config = flexos_safety();
  const uint64_t window = config.ticks(config.overrun_window_s);
  const uint64_t spacing = window / static_cast<uint64_t>(config.overrun_burst_count - 1) + 1;
  SupervisorRig rig(config);
  for (int n = 0; n < 200; ++n) {  // burst_count − 1 per window at most
    ++rig.clock_overruns;
    rig.run_flexos(spacing, torque_command(1.0, 1.0));
  }
  EXPECT_EQ(rig.supervisor.status().fault_count, 0);
}

TEST(SupervisorTiming, MissedBusCyclesCountWithTheClocksOverruns) {
  const SafetyConfig config = hpulse_safety();
  const auto burst = static_cast<uint32_t>(config.overrun_burst_count);
  SupervisorRig rig(config);
  rig.run_hpulse(10, spindle_command(5.0));
  SensorFrame frame = hpulse_frame(rig.tick);
  frame.missed_cycles = burst - 2;
  rig.step(frame, spindle_command(5.0));
  ++rig.clock_overruns;
  rig.run_hpulse(1, spindle_command(5.0));
  EXPECT_EQ(rig.supervisor.status().fault_count, 0);
  frame = hpulse_frame(rig.tick);
  frame.missed_cycles = 1;
  const ActuatorCommand out = rig.step(frame, spindle_command(5.0));
  EXPECT_EQ(rig.only_fault().code, FaultCode::kOverrunBurst);
  EXPECT_TRUE(is_hold(out));
}

TEST(SupervisorTiming, TheClocksOverrunsBeforeTheFirstTickAreNoBurst) {
  SupervisorRig rig(flexos_safety());
  rig.clock_overruns = 1000;
  rig.run_flexos(100, torque_command(1.0, 1.0));
  EXPECT_EQ(rig.supervisor.status().fault_count, 0);
}

TEST(SupervisorTiming, AHugeMissedCycleCountLatchesWithoutOverflowingTheRing) {
  SupervisorRig rig(flexos_safety());
  SensorFrame frame = flexos_frame(rig.tick);
  frame.missed_cycles = std::numeric_limits<uint32_t>::max();
  rig.step(frame, torque_command(1.0, 1.0));
  EXPECT_EQ(rig.only_fault().code, FaultCode::kOverrunBurst);
  EXPECT_GE(rig.only_fault().value, rig.config().overrun_burst_count);
}

TEST(SupervisorTiming, OverrunsBeforeAClearDoNotCountAfterIt) {
  const SafetyConfig config = flexos_safety();
  SupervisorRig rig(config);
  SensorFrame frame = flexos_frame(rig.tick);
  frame.missed_cycles = static_cast<uint32_t>(config.overrun_burst_count) - 1;
  rig.step(frame, torque_command(1.0, 1.0));
  rig.supervisor.estop(rig.tick);
  rig.device_enabled = false;
  rig.run_flexos(2, torque_command(0, 0, false));
  ASSERT_TRUE(rig.supervisor.clear(rig.tick));
  frame = flexos_frame(rig.tick);
  frame.missed_cycles = 1;
  rig.step(frame, torque_command(0, 0, false));
  EXPECT_EQ(rig.supervisor.state(), SafetyState::kDisabled);
  EXPECT_EQ(rig.supervisor.status().fault_count, 0);
}

TEST(SupervisorTiming, TheWatchdogsEmergencyStopLatchesAndStaysLatchedAfterItsRelease) {
  SupervisorRig rig(flexos_safety());
  rig.run_flexos(100, torque_command(4.0, 4.0));
  SensorFrame frame = flexos_frame(rig.tick);
  frame.emergency_stopped = true;
  EXPECT_TRUE(is_sto(rig.step(frame, torque_command(4.0, 4.0))));
  EXPECT_EQ(rig.only_fault().code, FaultCode::kWatchdog);
  EXPECT_EQ(rig.only_fault().source, FaultSource::kLoop);
  EXPECT_TRUE(is_sto(rig.run_flexos(100, torque_command(4.0, 4.0))));  // released: still latched
  EXPECT_EQ(rig.supervisor.state(), SafetyState::kFault);
}

}  // namespace
}  // namespace exo
