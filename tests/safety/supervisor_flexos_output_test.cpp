// Flexos torque path: the STO detectors (encoders, drive, command, clamp, timing) and
// the final clamp, asserted on the output the drive gets, cycle by cycle.
#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "tests/safety/supervisor_rig.hpp"

namespace exo {
namespace {

constexpr double kLeftNm = 6.0;
constexpr double kRightNm = -4.0;
constexpr uint64_t kOnset = 1000;

struct StoCase {
  std::string name;
  /// Changes the nominal frame and the device's command `since` ticks after kOnset.
  std::function<void(SensorFrame*, ActuatorCommand*, uint64_t since)> inject;
  FaultCode code;
  FaultSource source;
  int arm;
  uint64_t earliest;  ///< detection tick − kOnset, at least
  uint64_t latest;    ///< ... at most
};

std::vector<StoCase> sto_cases(const SafetyConfig& c) {
  const double kt = c.torque_constant_Nm_per_A;
  const uint64_t plausibility = c.ticks(c.plausibility_s);
  const double drive_rx_before_s = flexos_frame(kOnset - 1).arm[1].drive_rx_t_s;
  return {
      {"motor encoder NaN", [](SensorFrame* f, ActuatorCommand*, uint64_t) { f->arm[0].motor_rad = NAN; },
       FaultCode::kSensorNan, FaultSource::kEncoder, 0, 0, 0},
      {"deflection encoder +inf", [](SensorFrame* f, ActuatorCommand*, uint64_t) { f->arm[1].deflection_rad = INFINITY; },
       FaultCode::kSensorNan, FaultSource::kEncoder, 1, 0, 0},
      {"drive current NaN", [](SensorFrame* f, ActuatorCommand*, uint64_t) { f->arm[0].current_A = NAN; },
       FaultCode::kSensorNan, FaultSource::kDrive, 0, 0, 0},
      // overcurrent_s = 2 ms: the second cycle above overcurrent_A latches.
      {"current above overcurrent_A",
       [c](SensorFrame* f, ActuatorCommand*, uint64_t) { f->arm[1].current_A = -(c.overcurrent_A + 1); },
       FaultCode::kOvercurrent, FaultSource::kDrive, 1, c.ticks(c.overcurrent_s) - 1, c.ticks(c.overcurrent_s) - 1},
      // The last answer came at kOnset − 1; drive_timeout_s = 3 ms.
      {"drive not answering",
       [drive_rx_before_s](SensorFrame* f, ActuatorCommand*, uint64_t) { f->arm[1].drive_rx_t_s = drive_rx_before_s; },
       FaultCode::kDriveTimeout, FaultSource::kDrive, 1, c.ticks(c.drive_timeout_s) - 1, c.ticks(c.drive_timeout_s)},
      // The deflection encoder sticks at 0 while the current says 5 N·m: the filtered
      // difference passes plausibility_Nm after ~10 ms, then plausibility_s.
      {"deflection stuck while the current flows",
       [kt](SensorFrame* f, ActuatorCommand*, uint64_t) { f->arm[0].current_A = 5.0 / kt; },
       FaultCode::kSeaPlausibility, FaultSource::kDrive, 0, plausibility,
       plausibility + c.ticks(3 * c.plausibility_filter_s)},
      {"torque command NaN", [](SensorFrame*, ActuatorCommand* cmd, uint64_t) { cmd->arm[0].motor_torque_Nm = NAN; },
       FaultCode::kCmdNan, FaultSource::kDrive, 0, 0, 0},
      {"torque command -inf",
       [](SensorFrame*, ActuatorCommand* cmd, uint64_t) { cmd->arm[1].motor_torque_Nm = -INFINITY; },
       FaultCode::kCmdNan, FaultSource::kDrive, 1, 0, 0},
      // gain ×10: clamped at the cap for clamp_s, then clamp_active.
      {"torque command ten times too large",
       [](SensorFrame*, ActuatorCommand* cmd, uint64_t) { cmd->arm[0].motor_torque_Nm = 10 * kLeftNm; },
       FaultCode::kClampActive, FaultSource::kDrive, 0, c.ticks(c.clamp_s) - 1, c.ticks(c.clamp_s) - 1},
      // 2 missed bus cycles per cycle: overrun_burst_count (10) within the window after 5 cycles.
      {"overrun burst", [](SensorFrame* f, ActuatorCommand*, uint64_t) { f->missed_cycles = 2; },
       FaultCode::kOverrunBurst, FaultSource::kLoop, -1, 4, 4},
      {"watchdog cut the torque", [](SensorFrame* f, ActuatorCommand*, uint64_t) { f->emergency_stopped = true; },
       FaultCode::kWatchdog, FaultSource::kLoop, -1, 0, 0},
  };
}

TEST(SupervisorFlexosOutput, EachTorquePathFaultLatchesInTimeAndCutsTheTorqueInTheDetectionCycle) {
  const SafetyConfig config = flexos_safety();
  const double limit_Nm = std::min(config.torque_cap_Nm, config.current_cap_A * config.torque_constant_Nm_per_A);
  for (const StoCase& c : sto_cases(config)) {
    SCOPED_TRACE(c.name);
    SupervisorRig rig(config);
    rig.run_flexos(kOnset, torque_command(kLeftNm, kRightNm));
    ASSERT_EQ(rig.supervisor.state(), SafetyState::kEnabled);
    bool seen = false;
    for (uint64_t since = 0; since <= c.latest + 50; ++since) {
      SensorFrame frame = flexos_frame(rig.tick);
      ActuatorCommand command = torque_command(kLeftNm, kRightNm);
      c.inject(&frame, &command, since);
      const uint64_t tick = rig.tick;
      const ActuatorCommand out = rig.step(frame, command);
      if (!seen && rig.supervisor.state() != SafetyState::kFault) {
        ASSERT_LT(since, c.latest) << "not detected in time";
        for (int i = 0; i < kArmCount; ++i) {
          const double wanted = command.arm[static_cast<size_t>(i)].motor_torque_Nm;
          EXPECT_TRUE(out.arm[static_cast<size_t>(i)].motor_enabled);
          EXPECT_EQ(out.arm[static_cast<size_t>(i)].motor_torque_Nm, std::clamp(wanted, -limit_Nm, limit_Nm));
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
        EXPECT_EQ(first.reaction, Reaction::kSto);
        EXPECT_EQ(rig.supervisor.reaction(), Reaction::kSto);
      }
      // STO from the detection cycle on (docs/safety.md: within 3 ms of detection).
      EXPECT_TRUE(is_sto(out)) << "since " << since;
      EXPECT_EQ(rig.supervisor.state(), SafetyState::kFault);
    }
    EXPECT_TRUE(seen);
  }
}

TEST(SupervisorFlexosOutput, ALaterStoFaultDuringAnSs1RampSwitchesToStoAtOnce) {
  SupervisorRig rig(flexos_safety());
  rig.run_flexos(kOnset, torque_command(kLeftNm, kRightNm));
  for (int n = 0; n < 50; ++n) {
    SensorFrame frame = flexos_frame(rig.tick);
    frame.arm[0].imu_q_deg = NAN;
    const ActuatorCommand out = rig.step(frame, torque_command(kLeftNm, kRightNm));
    ASSERT_TRUE(out.arm[0].motor_enabled);
    ASSERT_GT(std::fabs(out.arm[0].motor_torque_Nm), 0.0);
  }
  EXPECT_EQ(rig.supervisor.reaction(), Reaction::kSs1);
  SensorFrame frame = flexos_frame(rig.tick);
  frame.arm[0].imu_q_deg = NAN;
  frame.arm[1].motor_rad = NAN;  // encoder fault: STO
  EXPECT_TRUE(is_sto(rig.step(frame, torque_command(kLeftNm, kRightNm))));
  EXPECT_EQ(rig.supervisor.reaction(), Reaction::kSto);
  EXPECT_EQ(rig.supervisor.status().fault_count, 2);
  EXPECT_TRUE(is_sto(rig.run_flexos(10, torque_command(kLeftNm, kRightNm))));
}

TEST(SupervisorFlexosOutput, AnSs1FaultAfterAnStoFaultKeepsSto) {
  SupervisorRig rig(flexos_safety());
  rig.run_flexos(10, torque_command(kLeftNm, kRightNm));
  SensorFrame frame = flexos_frame(rig.tick);
  frame.arm[0].current_A = NAN;
  EXPECT_TRUE(is_sto(rig.step(frame, torque_command(kLeftNm, kRightNm))));
  frame = flexos_frame(rig.tick);
  frame.trunk_deg = NAN;
  EXPECT_TRUE(is_sto(rig.step(frame, torque_command(kLeftNm, kRightNm))));
  EXPECT_EQ(rig.supervisor.reaction(), Reaction::kSto);
  EXPECT_EQ(rig.supervisor.status().fault_count, 2);
}

TEST(SupervisorFlexosOutput, TheFinalClampNeverLetsTheTorqueOrCurrentPassTheCaps) {
  // Shipped: torque_cap 12 N·m below current_cap·KT = 12.0015 N·m; hand-made: the current cap binds.
  SafetyConfig current_bound = flexos_safety();
  current_bound.current_cap_A = 10.0;
  for (const SafetyConfig& config : {flexos_safety(), current_bound}) {
    const double limit_Nm = std::min(config.torque_cap_Nm, config.current_cap_A * config.torque_constant_Nm_per_A);
    SCOPED_TRACE("limit " + std::to_string(limit_Nm));
    const double inputs[] = {0.0,
                             -0.0,
                             1.0,
                             limit_Nm,
                             -limit_Nm,
                             std::nextafter(limit_Nm, 100.0),
                             -std::nextafter(limit_Nm, 100.0),
                             config.torque_cap_Nm + 0.001,
                             1e6,
                             -1e6,
                             DBL_MAX,
                             -DBL_MAX,
                             DBL_MIN,
                             std::numeric_limits<double>::denorm_min(),
                             INFINITY,
                             -INFINITY,
                             NAN,
                             -NAN};
    for (const double input : inputs) {
      SCOPED_TRACE("command " + std::to_string(input));
      SupervisorRig rig(config);
      for (int n = 0; n < 100; ++n) {
        const ActuatorCommand out = rig.step(flexos_frame(rig.tick), torque_command(input, -input));
        for (const ArmActuation& arm : out.arm) {
          ASSERT_TRUE(std::isfinite(arm.motor_torque_Nm));
          ASSERT_LE(std::fabs(arm.motor_torque_Nm), limit_Nm);
          ASSERT_LE(std::fabs(arm.motor_torque_Nm) / config.torque_constant_Nm_per_A, config.current_cap_A);
          ASSERT_LE(std::fabs(arm.motor_torque_Nm), config.torque_cap_Nm);
        }
      }
    }
  }
}

TEST(SupervisorFlexosOutput, ACommandAtTheCapPassesAndOneAboveItIsClampedToTheCapKeepingItsSign) {
  const SafetyConfig config = flexos_safety();
  SupervisorRig rig(config);
  ActuatorCommand out = rig.step(flexos_frame(rig.tick), torque_command(config.torque_cap_Nm, -3.0));
  EXPECT_EQ(out.arm[0].motor_torque_Nm, config.torque_cap_Nm);
  EXPECT_EQ(out.arm[1].motor_torque_Nm, -3.0);
  EXPECT_EQ(rig.supervisor.status().clamp_cycles, 0u);
  out = rig.step(flexos_frame(rig.tick), torque_command(2.0, -40.0));
  EXPECT_EQ(out.arm[0].motor_torque_Nm, 2.0);
  EXPECT_EQ(out.arm[1].motor_torque_Nm, -config.torque_cap_Nm);
  EXPECT_EQ(rig.supervisor.status().clamp_cycles, 1u);
}

TEST(SupervisorFlexosOutput, ClampActiveNeedsClampSOfClampingWithoutAPauseOfClampS) {
  const SafetyConfig config = flexos_safety();
  const uint64_t clamp_ticks = config.ticks(config.clamp_s);
  SupervisorRig rig(config);
  // clamp_ticks − 1 clamped cycles, then a pause of clamp_s, again: no fault, every
  // clamped cycle counted.
  for (int round = 0; round < 3; ++round) {
    for (uint64_t n = 0; n + 1 < clamp_ticks; ++n) {
      const ActuatorCommand out = rig.step(flexos_frame(rig.tick), torque_command(-30.0, 1.0));
      EXPECT_EQ(out.arm[0].motor_torque_Nm, -config.torque_cap_Nm);
    }
    rig.run_flexos(clamp_ticks, torque_command(1.0, 1.0));
  }
  EXPECT_EQ(rig.supervisor.status().fault_count, 0);
  EXPECT_EQ(rig.supervisor.status().clamp_cycles, 3 * (clamp_ticks - 1));
  // clamp_ticks in a row: the last one latches clamp_active and is already STO.
  for (uint64_t n = 0; n < clamp_ticks; ++n) {
    const ActuatorCommand out = rig.step(flexos_frame(rig.tick), torque_command(1.0, 30.0));
    if (n + 1 < clamp_ticks) {
      EXPECT_EQ(out.arm[1].motor_torque_Nm, config.torque_cap_Nm);
      EXPECT_EQ(out.arm[0].motor_torque_Nm, 1.0);
    } else {
      EXPECT_TRUE(is_sto(out));
    }
  }
  const FaultRecord fault = rig.only_fault();
  EXPECT_EQ(fault.code, FaultCode::kClampActive);
  EXPECT_EQ(fault.arm, 1);
  EXPECT_EQ(fault.value, 30.0);
}

TEST(SupervisorFlexosOutput, AnIntermittentlyActiveClampLatchesClampActiveToo) {
  // A controller with ten times its gain oscillates about the cap: clamped for a few
  // cycles, then not, again and again.
  const SafetyConfig config = flexos_safety();
  const uint64_t clamp_ticks = config.ticks(config.clamp_s);
  SupervisorRig rig(config);
  uint64_t clamped = 0;
  for (uint64_t n = 0; n < 10 * clamp_ticks && rig.supervisor.state() != SafetyState::kFault; ++n) {
    const bool above = n % 8 < 4;  // 4 cycles above the cap, 4 below
    clamped += above ? 1 : 0;
    const ActuatorCommand out = rig.step(flexos_frame(rig.tick), torque_command(above ? 14.0 : 9.0, 1.0));
    if (rig.supervisor.state() != SafetyState::kFault) {
      EXPECT_LE(out.arm[0].motor_torque_Nm, config.torque_cap_Nm);
    } else {
      EXPECT_TRUE(is_sto(out));
    }
  }
  EXPECT_EQ(rig.only_fault().code, FaultCode::kClampActive);
  EXPECT_EQ(clamped, clamp_ticks);
}

TEST(SupervisorFlexosOutput, ADisabledArmOutputsZeroAndNeitherCountsForTheClampNorForCmdNan) {
  const SafetyConfig config = flexos_safety();
  SupervisorRig rig(config);
  ActuatorCommand command = torque_command(50.0, NAN, false);
  for (uint64_t n = 0; n < 3 * config.ticks(config.clamp_s); ++n) {
    const ActuatorCommand out = rig.step(flexos_frame(rig.tick), command);
    EXPECT_TRUE(is_sto(out));
  }
  EXPECT_EQ(rig.supervisor.status().fault_count, 0);
  EXPECT_EQ(rig.supervisor.status().clamp_cycles, 0u);
  // One arm enabled: only it gets torque.
  command.arm[0].motor_enabled = true;
  command.arm[0].motor_torque_Nm = 2.5;
  const ActuatorCommand out = rig.step(flexos_frame(rig.tick), command);
  EXPECT_TRUE(out.arm[0].motor_enabled);
  EXPECT_EQ(out.arm[0].motor_torque_Nm, 2.5);
  EXPECT_FALSE(out.arm[1].motor_enabled);
  EXPECT_EQ(out.arm[1].motor_torque_Nm, 0.0);
}

TEST(SupervisorFlexosOutput, ADisabledDeviceGetsStoWhateverItCommands) {
  SupervisorRig rig(flexos_safety());
  rig.device_enabled = false;
  for (int n = 0; n < 50; ++n) EXPECT_TRUE(is_sto(rig.step(flexos_frame(rig.tick), torque_command(5.0, -5.0))));
  EXPECT_EQ(rig.supervisor.state(), SafetyState::kDisabled);
  EXPECT_EQ(rig.supervisor.status().clamp_cycles, 0u);
  rig.device_enabled = true;
  const ActuatorCommand out = rig.step(flexos_frame(rig.tick), torque_command(5.0, -5.0));
  EXPECT_EQ(out.arm[0].motor_torque_Nm, 5.0);
  EXPECT_EQ(rig.supervisor.state(), SafetyState::kEnabled);
}

TEST(SupervisorFlexosOutput, CmdNanWhileDisabledOrOnADisabledMotorIsNoFault) {
  SupervisorRig rig(flexos_safety());
  ActuatorCommand command = torque_command(NAN, NAN, false);
  for (int n = 0; n < 5; ++n) EXPECT_TRUE(is_sto(rig.step(flexos_frame(rig.tick), command)));
  EXPECT_EQ(rig.supervisor.status().fault_count, 0);
  command.arm[1].motor_enabled = true;  // now a motor the device runs gets NaN
  EXPECT_TRUE(is_sto(rig.step(flexos_frame(rig.tick), command)));
  EXPECT_EQ(rig.only_fault().code, FaultCode::kCmdNan);
  EXPECT_EQ(rig.only_fault().arm, 1);
}

}  // namespace
}  // namespace exo
