// H-PULSE: every detector holds the spindles (quick stop at the present position)
// from its detection cycle; idle, homing and the homing-required flags.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "tests/safety/supervisor_rig.hpp"

namespace exo {
namespace {

constexpr uint64_t kOnset = 1000;
constexpr double kPositionMm = 5.0;

struct HoldCase {
  std::string name;
  /// Changes the nominal frame and the device's command `since` ticks after kOnset.
  std::function<void(SensorFrame*, ActuatorCommand*, uint64_t since)> inject;
  FaultCode code;
  FaultSource source;
  int arm;
  uint64_t earliest;  ///< detection tick − kOnset, at least
  uint64_t latest;    ///< ... at most
  bool homing_required = false;
};

std::vector<HoldCase> hold_cases(const SafetyConfig& c) {
  const SensorFrame before = hpulse_frame(kOnset - 1, kPositionMm);
  const uint64_t stall = c.ticks(c.stall_s);
  return {
      {"angle NaN", [](SensorFrame* f, ActuatorCommand*, uint64_t) { f->arm[0].theta_deg = NAN; },
       FaultCode::kSensorNan, FaultSource::kAngle, 0, 0, 0},
      {"angle jump of 30 deg", [](SensorFrame* f, ActuatorCommand*, uint64_t) { f->arm[1].theta_deg += 30; },
       FaultCode::kSensorJump, FaultSource::kAngle, 1, 0, 0},
      // The reading due at kOnset never comes (stale_s = 5 ms; docs/safety.md: 10 ms).
      {"angle stale",
       [before](SensorFrame* f, ActuatorCommand*, uint64_t) {
         f->arm[0].theta_deg = before.arm[0].theta_deg;
         f->arm[0].angle_rx_t_s = before.arm[0].angle_rx_t_s;
       },
       FaultCode::kSensorStale, FaultSource::kAngle, 0, c.ticks(c.stale_s) - 1, c.ticks(c.stale_s)},
      {"spindle sensor not ok", [](SensorFrame* f, ActuatorCommand*, uint64_t) { f->arm[1].spindle_sensor_ok = false; },
       FaultCode::kSpindleSensorLost, FaultSource::kSpindle, 1, 0, 0, true},
      {"spindle position NaN", [](SensorFrame* f, ActuatorCommand*, uint64_t) { f->arm[0].spindle_mm = NAN; },
       FaultCode::kSpindleSensorLost, FaultSource::kSpindle, 0, 0, 0, true},
      {"end switch closed mid-travel", [](SensorFrame* f, ActuatorCommand*, uint64_t) { f->arm[0].end_switch = true; },
       FaultCode::kSpindleEndstop, FaultSource::kSpindle, 0, 0, 0, true},
      {"home switch closed mid-travel", [](SensorFrame* f, ActuatorCommand*, uint64_t) { f->arm[1].home_switch = true; },
       FaultCode::kSpindleEndstop, FaultSource::kSpindle, 1, 0, 0, true},
      {"spindle target NaN",
       [](SensorFrame*, ActuatorCommand* cmd, uint64_t) { cmd->arm[1].spindle_target_mm = NAN; },
       FaultCode::kCmdNan, FaultSource::kSpindle, 1, 0, 0},
      // Commanded 3 mm away from kOnset on (seen from the next cycle) without moving.
      {"spindle stalled", [](SensorFrame*, ActuatorCommand* cmd, uint64_t) { cmd->arm[0].spindle_target_mm = 8.0; },
       FaultCode::kSpindleStall, FaultSource::kSpindle, 0, stall, stall + 1},
      {"overrun burst", [](SensorFrame* f, ActuatorCommand*, uint64_t) { f->missed_cycles = 5; },
       FaultCode::kOverrunBurst, FaultSource::kLoop, -1, 1, 1},
      {"watchdog cut the drives", [](SensorFrame* f, ActuatorCommand*, uint64_t) { f->emergency_stopped = true; },
       FaultCode::kWatchdog, FaultSource::kLoop, -1, 0, 0},
  };
}

TEST(SupervisorHpulse, EachFaultLatchesInTimeAndHoldsBothSpindlesAtTheirPresentPositionFromTheDetectionCycle) {
  const SafetyConfig config = hpulse_safety();
  for (const HoldCase& c : hold_cases(config)) {
    SCOPED_TRACE(c.name);
    SupervisorRig rig(config);
    // Assisting, both spindles at their targets (not commanded to move).
    rig.run_hpulse(kOnset, spindle_command(kPositionMm), kPositionMm);
    ASSERT_EQ(rig.supervisor.state(), SafetyState::kEnabled);
    bool seen = false;
    for (uint64_t since = 0; since <= c.latest + 20; ++since) {
      SensorFrame frame = hpulse_frame(rig.tick, kPositionMm);
      ActuatorCommand command = spindle_command(kPositionMm);
      c.inject(&frame, &command, since);
      const uint64_t tick = rig.tick;
      const ActuatorCommand out = rig.step(frame, command);
      if (!seen && rig.supervisor.state() != SafetyState::kFault) {
        ASSERT_LT(since, c.latest) << "not detected in time";
        for (int i = 0; i < kArmCount; ++i) {
          EXPECT_TRUE(out.arm[static_cast<size_t>(i)].spindle_enabled);
          EXPECT_FALSE(out.arm[static_cast<size_t>(i)].spindle_quick_stop);
          EXPECT_EQ(out.arm[static_cast<size_t>(i)].spindle_target_mm,
                    command.arm[static_cast<size_t>(i)].spindle_target_mm);
        }
        continue;
      }
      if (!seen) {
        seen = true;
        EXPECT_GE(since, c.earliest) << "detected too early";
        const FaultRecord first = rig.supervisor.status().faults[0];
        EXPECT_EQ(first.code, c.code);
        EXPECT_EQ(first.source, c.source);
        EXPECT_EQ(first.arm, c.arm);
        EXPECT_EQ(first.tick, tick);
        EXPECT_EQ(first.reaction, Reaction::kHold);
        EXPECT_EQ(rig.supervisor.reaction(), Reaction::kHold);
        for (int i = 0; i < kArmCount; ++i)
          EXPECT_EQ(rig.supervisor.status().homing_required[static_cast<size_t>(i)], c.homing_required && i == c.arm);
      }
      // HOLD from the detection cycle on: quick stop at the present position.
      EXPECT_TRUE(is_hold(out)) << "since " << since;
      for (const ArmActuation& arm : out.arm) EXPECT_EQ(arm.spindle_target_mm, kPositionMm);
      EXPECT_EQ(rig.supervisor.state(), SafetyState::kFault);
    }
    EXPECT_TRUE(seen);
  }
}

TEST(SupervisorHpulse, HoldTargetsThePresentPositionAsTheSpindleComesToRest) {
  SupervisorRig rig(hpulse_safety());
  rig.run_hpulse(100, spindle_command(5.0), 5.0);
  rig.supervisor.estop(rig.tick);
  const double positions_mm[] = {5.01, 5.02, 5.025, 5.025};
  for (const double position_mm : positions_mm) {
    const ActuatorCommand out = rig.step(hpulse_frame(rig.tick, position_mm), spindle_command(9.0));
    EXPECT_TRUE(is_hold(out));
    EXPECT_EQ(out.arm[0].spindle_target_mm, position_mm);
  }
  // The sensor lost while holding: the last known position.
  SensorFrame frame = hpulse_frame(rig.tick, 5.025);
  frame.arm[1].spindle_sensor_ok = false;
  frame.arm[1].spindle_mm = NAN;
  const ActuatorCommand out = rig.step(frame, spindle_command(9.0));
  EXPECT_EQ(out.arm[1].spindle_target_mm, 5.025);
}

TEST(SupervisorHpulse, ASpindleMovingAtItsSpeedOrArrivedIsNoStall) {
  const SafetyConfig config = hpulse_safety();
  SupervisorRig rig(config);
  double position_mm = 2.0;
  const double step_mm = config.spindle_speed_mm_per_s / config.loop_rate_Hz;
  for (int n = 0; n < 10000; ++n) {  // 10 s: 2 → 6 mm at speed, then arrived and standing
    position_mm = std::min(6.0, position_mm + step_mm);
    rig.step(hpulse_frame(rig.tick, position_mm), spindle_command(6.0));
  }
  // Standing within stall_tolerance of the target counts as arrived.
  rig.run_hpulse(2000, spindle_command(6.0 + 0.9 * config.stall_tolerance_mm), 6.0);
  EXPECT_EQ(rig.supervisor.status().fault_count, 0);
  EXPECT_EQ(rig.supervisor.state(), SafetyState::kEnabled);
}

TEST(SupervisorHpulse, ASpindleCreepingBelowStallProgressStalls) {
  const SafetyConfig config = hpulse_safety();
  SupervisorRig rig(config);
  // Progress at a quarter of stall_progress per stall_s toward a target 3 mm away.
  const double creep_mm = config.stall_progress_mm / 4 / static_cast<double>(config.ticks(config.stall_s));
  double position_mm = 3.0;
  while (rig.supervisor.state() != SafetyState::kFault && rig.tick < 5000) {
    position_mm += creep_mm;
    ActuatorCommand command = spindle_command(6.0);
    command.arm[1].spindle_target_mm = position_mm;  // the right spindle is where it should be
    rig.step(hpulse_frame(rig.tick, position_mm), command);
  }
  const FaultRecord fault = rig.only_fault();
  EXPECT_EQ(fault.code, FaultCode::kSpindleStall);
  EXPECT_NEAR(static_cast<double>(fault.tick), static_cast<double>(config.ticks(config.stall_s)), 2);
}

TEST(SupervisorHpulse, SwitchesClosedAtTheirOwnEndAreNoEndstopFault) {
  const SafetyConfig config = hpulse_safety();
  SupervisorRig rig(config);
  SensorFrame frame = hpulse_frame(rig.tick, config.endstop_tolerance_mm * 0.5);
  frame.arm[0].home_switch = true;
  rig.step(frame, spindle_command(0.0));
  frame = hpulse_frame(rig.tick, config.spindle_range_mm - config.endstop_tolerance_mm * 0.5);
  frame.arm[1].end_switch = true;
  rig.step(frame, spindle_command(config.spindle_range_mm));
  EXPECT_EQ(rig.supervisor.status().fault_count, 0);
  // A switch closed beyond the tolerance latches, with its position as the value.
  frame = hpulse_frame(rig.tick, config.spindle_range_mm - config.endstop_tolerance_mm * 1.5);
  frame.arm[1].end_switch = true;
  rig.step(frame, spindle_command(config.spindle_range_mm));
  EXPECT_EQ(rig.only_fault().code, FaultCode::kSpindleEndstop);
  EXPECT_EQ(rig.only_fault().value, frame.arm[1].spindle_mm);
}

TEST(SupervisorHpulse, ADisabledDeviceGetsIdleSpindlesAtTheirPositionWithoutQuickStop) {
  SupervisorRig rig(hpulse_safety());
  rig.device_enabled = false;
  const ActuatorCommand out = rig.run_hpulse(20, spindle_command(9.0), 4.2);
  for (const ArmActuation& arm : out.arm) {
    EXPECT_FALSE(arm.spindle_enabled);
    EXPECT_FALSE(arm.spindle_quick_stop);
    EXPECT_EQ(arm.spindle_target_mm, 4.2);
  }
  EXPECT_EQ(rig.supervisor.state(), SafetyState::kDisabled);
}

TEST(SupervisorHpulse, AHomingRunPassesTheDeviceCommandWhileDisabled) {
  SupervisorRig rig(hpulse_safety());
  rig.device_enabled = false;
  rig.device_homing = true;
  const ActuatorCommand out = rig.run_hpulse(20, spindle_command(-1.0), 4.2);
  for (const ArmActuation& arm : out.arm) {
    EXPECT_TRUE(arm.spindle_enabled);
    EXPECT_EQ(arm.spindle_target_mm, -1.0);
  }
  EXPECT_EQ(rig.supervisor.state(), SafetyState::kHoming);
}

/// What the H-PULSE device commands on the cycle its home switch closes: the
/// encoder re-zeroed there, the spindle idle at spring 0 (homing over).
ActuatorCommand set_zero_command() {
  ActuatorCommand command = spindle_command(0.0, false);
  for (ArmActuation& arm : command.arm) arm.spindle_set_zero = true;
  return command;
}

TEST(SupervisorHpulse, AHomingRunEndingInAReZeroOnTheHomeSwitchClearsHomingRequired) {
  SupervisorRig rig(hpulse_safety());
  rig.run_hpulse(10, spindle_command(kPositionMm), kPositionMm);
  SensorFrame frame = hpulse_frame(rig.tick, kPositionMm);
  frame.arm[0].spindle_sensor_ok = false;
  rig.step(frame, spindle_command(kPositionMm));
  ASSERT_TRUE(rig.supervisor.status().homing_required[0]);
  EXPECT_FALSE(rig.supervisor.status().homing_required[1]);
  rig.device_enabled = false;
  rig.step(hpulse_frame(rig.tick, kPositionMm), spindle_command(kPositionMm, false));
  ASSERT_TRUE(rig.supervisor.clear(rig.tick));
  EXPECT_TRUE(rig.supervisor.status().homing_required[0]);  // clear does not find the position

  // `home`: the reading is 1.5 mm off (sensor_lost magnitude); the home switch closes
  // where the spindle reads 1.5 mm.
  rig.device_homing = true;
  double reading_mm = kPositionMm;
  while (reading_mm > 1.5) {
    reading_mm = std::max(1.5, reading_mm - 0.0004);
    const ActuatorCommand out = rig.step(hpulse_frame(rig.tick, reading_mm), spindle_command(reading_mm - 12));
    ASSERT_TRUE(out.arm[0].spindle_enabled);  // the homing run's command passes
    ASSERT_FALSE(out.arm[0].spindle_set_zero);
  }
  EXPECT_EQ(rig.supervisor.state(), SafetyState::kHoming);
  frame = hpulse_frame(rig.tick, 1.5);
  frame.arm[0].home_switch = frame.arm[1].home_switch = true;
  rig.device_homing = false;  // the device ends the run in the cycle the switch closes
  ActuatorCommand out = rig.step(frame, set_zero_command());
  EXPECT_TRUE(out.arm[0].spindle_set_zero && out.arm[1].spindle_set_zero);
  EXPECT_FALSE(out.arm[0].spindle_enabled);
  EXPECT_FALSE(rig.supervisor.status().homing_required[0]);
  // The drive may take a few cycles to show the new zero on the closed switch: no
  // end-stop fault meanwhile.
  for (int n = 0; n < 5; ++n) {
    out = rig.step(frame, spindle_command(0.0, false));
    EXPECT_FALSE(out.arm[0].spindle_set_zero);
  }
  frame = hpulse_frame(rig.tick, 0.0);  // re-zeroed
  frame.arm[0].home_switch = frame.arm[1].home_switch = true;
  rig.step(frame, spindle_command(0.0, false));
  EXPECT_EQ(rig.supervisor.status().fault_count, 0);
  EXPECT_EQ(rig.supervisor.state(), SafetyState::kDisabled);
  // From then on the home switch is judged again.
  frame = hpulse_frame(rig.tick, 3.0);
  frame.arm[0].home_switch = true;
  rig.step(frame, spindle_command(3.0, false));
  EXPECT_EQ(rig.only_fault().code, FaultCode::kSpindleEndstop);
}

TEST(SupervisorHpulse, ASpindleReZeroPassesOnTheHomeSwitchInEveryStateAndNowhereElse) {
  for (const bool latched : {false, true}) {
    for (const bool enabled : {false, true}) {
      SCOPED_TRACE(std::string(latched ? "fault latched" : "no fault") + (enabled ? ", enabled" : ", disabled"));
      SupervisorRig rig(hpulse_safety());
      rig.device_enabled = enabled;
      rig.run_hpulse(5, spindle_command(0.02, enabled), 0.02);
      if (latched) rig.supervisor.estop(rig.tick);
      ActuatorCommand out = rig.step(hpulse_frame(rig.tick, 0.02), set_zero_command());
      EXPECT_FALSE(out.arm[0].spindle_set_zero || out.arm[1].spindle_set_zero);  // switch open
      SensorFrame frame = hpulse_frame(rig.tick, 0.02);
      frame.arm[1].home_switch = true;
      out = rig.step(frame, set_zero_command());
      EXPECT_FALSE(out.arm[0].spindle_set_zero);
      EXPECT_TRUE(out.arm[1].spindle_set_zero);
    }
  }
}

TEST(SupervisorHpulse, AHomingRunThatEndsWithoutAReZeroKeepsHomingRequired) {
  SupervisorRig rig(hpulse_safety());
  SensorFrame frame = hpulse_frame(rig.tick, kPositionMm);
  frame.arm[1].spindle_sensor_ok = false;
  rig.step(frame, spindle_command(kPositionMm));
  rig.device_enabled = false;
  rig.step(hpulse_frame(rig.tick), spindle_command(kPositionMm, false));
  ASSERT_TRUE(rig.supervisor.clear(rig.tick));
  rig.device_homing = true;
  rig.run_hpulse(100, spindle_command(-1.0), 4.9);
  rig.device_homing = false;  // aborted (e.g. `disable`)
  rig.run_hpulse(2, spindle_command(4.9, false), 4.9);
  EXPECT_TRUE(rig.supervisor.status().homing_required[1]);
}

TEST(SupervisorHpulse, WhileThePositionIsUnknownTheSwitchesAreNotJudged) {
  SupervisorRig rig(hpulse_safety());
  SensorFrame frame = hpulse_frame(rig.tick, 5.0);
  frame.arm[0].spindle_sensor_ok = false;
  rig.step(frame, spindle_command(5.0));
  rig.device_enabled = false;
  rig.step(hpulse_frame(rig.tick, 5.0), spindle_command(5.0, false));
  ASSERT_TRUE(rig.supervisor.clear(rig.tick));
  frame = hpulse_frame(rig.tick, 6.5);  // 1.5 mm off now
  frame.arm[0].end_switch = true;
  rig.step(frame, spindle_command(6.5, false));
  EXPECT_EQ(rig.supervisor.status().fault_count, 0);
  frame.arm[1].end_switch = true;  // the other side's position is known
  rig.step(frame, spindle_command(6.5, false));
  EXPECT_EQ(rig.only_fault().arm, 1);
}

TEST(SupervisorHpulse, ATargetReversalMidTravelGivesTheSpindleStallSFromTheReversal) {
  const SafetyConfig config = hpulse_safety();
  const uint64_t stall_ticks = config.ticks(config.stall_s);
  SupervisorRig rig(config);
  const double step_mm = config.spindle_speed_mm_per_s / config.loop_rate_Hz;
  double position_mm = 4.0;
  for (int n = 0; n < 2000; ++n) {  // toward 0
    position_mm -= step_mm;
    rig.step(hpulse_frame(rig.tick, position_mm), spindle_command(0.0));
  }
  // The target now above: the spindle decelerates and returns (here: stands for 60 %
  // of stall_s, then makes stall_progress in a quarter of it).
  for (uint64_t n = 0; n < stall_ticks * 6 / 10; ++n) rig.step(hpulse_frame(rig.tick, position_mm), spindle_command(8.0));
  for (int n = 0; n < 1000; ++n) {
    position_mm += step_mm;
    rig.step(hpulse_frame(rig.tick, position_mm), spindle_command(8.0));
  }
  EXPECT_EQ(rig.supervisor.status().fault_count, 0);
  // Standing after a reversal for stall_s stalls.
  rig.run_hpulse(stall_ticks + 2, spindle_command(0.0), position_mm);
  EXPECT_EQ(rig.supervisor.status().faults[0].code, FaultCode::kSpindleStall);
}

TEST(SupervisorHpulse, AHomeSwitchClosedMidTravelOutsideHomingIsAnEndstopFault) {
  SupervisorRig rig(hpulse_safety());
  rig.device_enabled = false;
  SensorFrame frame = hpulse_frame(rig.tick, 3.0);
  frame.arm[0].home_switch = true;
  const ActuatorCommand out = rig.step(frame, spindle_command(3.0, false));
  EXPECT_EQ(rig.only_fault().code, FaultCode::kSpindleEndstop);
  EXPECT_TRUE(is_hold(out));
}

}  // namespace
}  // namespace exo
