// Flexos angle and trunk sensors: each detector's reaction (SS1 on both sides, then
// STO), cycle by cycle, and its latency.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "tests/safety/supervisor_rig.hpp"

namespace exo {
namespace {

constexpr double kLeftNm = 6.0;
constexpr double kRightNm = -4.0;
/// A tick at which the IMUs deliver a new sample (a multiple of kImuTicks).
constexpr uint64_t kOnset = 1000;

struct SensorCase {
  std::string name;
  /// Changes the nominal frame of a tick `since` ticks after kOnset (since ≥ 0).
  std::function<void(SensorFrame*, uint64_t since)> inject;
  FaultCode code;
  FaultSource source;
  int arm;
  uint64_t earliest;  ///< detection tick − kOnset, at least
  uint64_t latest;    ///< ... at most
};

/// The angle the nominal frame reads just before kOnset (arm `arm`, or the trunk for −1).
double reading_before_onset(int arm) {
  const SensorFrame before = flexos_frame(kOnset - 1);
  return arm < 0 ? before.trunk_deg : before.arm[static_cast<size_t>(arm)].imu_q_deg;
}

std::vector<SensorCase> ss1_cases() {
  const double stamp_before_s = flexos_frame(kOnset - 1).arm[0].angle_rx_t_s;
  return {
      {"arm IMU angle NaN", [](SensorFrame* f, uint64_t) { f->arm[0].imu_q_deg = NAN; }, FaultCode::kSensorNan,
       FaultSource::kAngle, 0, 0, 0},
      {"arm IMU rate +inf", [](SensorFrame* f, uint64_t) { f->arm[1].imu_rate_dps = INFINITY; },
       FaultCode::kSensorNan, FaultSource::kAngle, 1, 0, 0},
      {"back IMU angle NaN", [](SensorFrame* f, uint64_t) { f->trunk_deg = NAN; }, FaultCode::kSensorNan,
       FaultSource::kTrunk, -1, 0, 0},
      {"back IMU rate -inf", [](SensorFrame* f, uint64_t) { f->trunk_rate_dps = -INFINITY; }, FaultCode::kSensorNan,
       FaultSource::kTrunk, -1, 0, 0},
      {"arm IMU jump of 30 deg", [](SensorFrame* f, uint64_t) { f->arm[0].imu_q_deg += 30; }, FaultCode::kSensorJump,
       FaultSource::kAngle, 0, 0, 0},
      {"back IMU jump of -30 deg", [](SensorFrame* f, uint64_t) { f->trunk_deg -= 30; }, FaultCode::kSensorJump,
       FaultSource::kTrunk, -1, 0, 0},
      {"arm IMU rate at its range", [](SensorFrame* f, uint64_t) { f->arm[1].imu_rate_dps = 2000; },
       FaultCode::kImuSaturation, FaultSource::kAngle, 1, 0, 0},
      {"back IMU rate at its negative range", [](SensorFrame* f, uint64_t) { f->trunk_rate_dps = -2000; },
       FaultCode::kImuSaturation, FaultSource::kTrunk, -1, 0, 0},
      // The sample due at kOnset never comes: 15 ms stale limit, 10 ms IMU period.
      {"arm IMU stale",
       [stamp_before_s](SensorFrame* f, uint64_t) {
         f->arm[0].imu_q_deg = reading_before_onset(0);
         f->arm[0].angle_rx_t_s = stamp_before_s;
       },
       FaultCode::kSensorStale, FaultSource::kAngle, 0, 4, 6},
      {"back IMU stale",
       [stamp_before_s](SensorFrame* f, uint64_t) {
         f->trunk_deg = reading_before_onset(-1);
         f->trunk_rx_t_s = stamp_before_s;
       },
       FaultCode::kSensorStale, FaultSource::kTrunk, -1, 4, 6},
      // Fresh stamps, repeated value, the link moving 100 deg/s: frozen 100 ms after
      // the last change (kOnset − kImuTicks).
      {"arm IMU frozen while the link moves",
       [](SensorFrame* f, uint64_t since) {
         f->arm[0].imu_q_deg = reading_before_onset(0);
         f->arm[0].motor_rad += 100.0 * static_cast<double>(since) / 1000 * std::numbers::pi / 180;
       },
       FaultCode::kSensorFrozen, FaultSource::kAngle, 0, 90, 91},
  };
}

bool latched(const Supervisor& supervisor, FaultCode code, FaultSource source, int arm) {
  const SafetyStatus& status = supervisor.status();
  for (int i = 0; i < status.fault_count; ++i) {
    const FaultRecord& f = status.faults[static_cast<size_t>(i)];
    if (f.code == code && f.source == source && f.arm == arm) return true;
  }
  return false;
}

TEST(SupervisorSensors, EachAngleSensorFaultLatchesInTimeAndRampsBothSidesToZeroWithinTheSs1Ramp) {
  const SafetyConfig config = flexos_safety();
  const uint64_t ramp_ticks = config.ticks(config.ss1_ramp_s);
  ASSERT_LE(ramp_ticks, 250u);  // docs/safety.md: SS1 at 0 N·m within 250 ms
  for (const SensorCase& c : ss1_cases()) {
    SCOPED_TRACE(c.name);
    SupervisorRig rig(config);
    const ActuatorCommand command = torque_command(kLeftNm, kRightNm);
    ActuatorCommand out = rig.run_flexos(kOnset, command);
    ASSERT_EQ(rig.supervisor.state(), SafetyState::kEnabled);
    ASSERT_EQ(out.arm[0].motor_torque_Nm, kLeftNm);

    uint64_t detected = 0;
    bool seen = false;
    for (uint64_t since = 0; since < c.latest + ramp_ticks + 60; ++since) {
      SensorFrame frame = flexos_frame(rig.tick);
      c.inject(&frame, since);
      const uint64_t tick = rig.tick;
      out = rig.step(frame, command);
      if (!seen) {
        if (rig.supervisor.state() != SafetyState::kFault) {
          // Not yet detected: the command passes untouched.
          ASSERT_LT(since, c.latest) << "not detected in time";
          EXPECT_TRUE(out.arm[0].motor_enabled && out.arm[1].motor_enabled);
          EXPECT_EQ(out.arm[0].motor_torque_Nm, kLeftNm);
          EXPECT_EQ(out.arm[1].motor_torque_Nm, kRightNm);
          continue;
        }
        seen = true;
        detected = tick;
        EXPECT_GE(since, c.earliest) << "detected too early";
        EXPECT_TRUE(latched(rig.supervisor, c.code, c.source, c.arm));
        const FaultRecord first = rig.supervisor.status().faults[0];
        EXPECT_EQ(first.code, c.code);
        EXPECT_EQ(first.tick, tick);
        EXPECT_EQ(first.reaction, Reaction::kSs1);
        EXPECT_EQ(rig.supervisor.reaction(), Reaction::kSs1);
      }
      // SS1: each side within |τ at the fault|·(1 − elapsed/ramp), motors on until 0.
      const uint64_t elapsed = tick - detected;
      const double fraction = 1.0 - static_cast<double>(elapsed) / static_cast<double>(ramp_ticks);
      EXPECT_EQ(rig.supervisor.state(), SafetyState::kFault);
      if (fraction > 0) {
        EXPECT_NEAR(out.arm[0].motor_torque_Nm, kLeftNm * fraction, 1e-9) << "elapsed " << elapsed;
        EXPECT_NEAR(out.arm[1].motor_torque_Nm, kRightNm * fraction, 1e-9) << "elapsed " << elapsed;
        EXPECT_TRUE(out.arm[0].motor_enabled && out.arm[1].motor_enabled) << "elapsed " << elapsed;
      } else {
        EXPECT_TRUE(is_sto(out)) << "elapsed " << elapsed;
        EXPECT_EQ(rig.supervisor.reaction(), Reaction::kSto);
      }
    }
    EXPECT_TRUE(seen);
  }
}

TEST(SupervisorSensors, AnSs1RampNeverExceedsItsEnvelopeWhateverTheDeviceCommands) {
  SupervisorRig rig(flexos_safety());
  rig.run_flexos(kOnset, torque_command(5.0, -5.0));
  const uint64_t ramp_ticks = rig.config().ticks(rig.config().ss1_ramp_s);
  for (uint64_t since = 0; since <= ramp_ticks + 5; ++since) {
    SensorFrame frame = flexos_frame(rig.tick);
    frame.arm[1].imu_q_deg = NAN;
    // The device goes wild: alternating full-cap commands of either sign, NaN on a disabled arm.
    const double wild_Nm = since % 2 == 0 ? 12.0 : -12.0;
    ActuatorCommand command = torque_command(wild_Nm, -wild_Nm);
    if (since % 7 == 3) {
      command.arm[1].motor_torque_Nm = NAN;
      command.arm[1].motor_enabled = false;
    }
    const ActuatorCommand out = rig.step(frame, command);
    const double envelope_Nm = 5.0 * std::max(0.0, 1.0 - static_cast<double>(since) / ramp_ticks);
    for (const ArmActuation& arm : out.arm) EXPECT_LE(std::fabs(arm.motor_torque_Nm), envelope_Nm + 1e-12);
  }
  EXPECT_TRUE(is_sto(rig.step(flexos_frame(rig.tick), torque_command(12.0, 12.0))));
}

TEST(SupervisorSensors, AnAngleAtTheImuRangeLatchesImuSaturation) {
  SafetyConfig config = flexos_safety();
  config.imu_angle_range_deg = 40.0;
  SupervisorRig rig(config);
  const ActuatorCommand command = torque_command(2.0, 2.0);
  rig.run_flexos(kOnset, command);
  SensorFrame frame = flexos_frame(rig.tick);
  frame.arm[0].imu_q_deg = 39.9;  // a plausible change from the nominal 31 deg, below the range
  rig.step(frame, command);
  EXPECT_EQ(rig.supervisor.state(), SafetyState::kEnabled);
  frame = flexos_frame(rig.tick);
  frame.arm[0].imu_q_deg = 40.0;  // at the range
  rig.step(frame, command);
  const FaultRecord fault = rig.only_fault();
  EXPECT_EQ(fault.code, FaultCode::kImuSaturation);
  EXPECT_EQ(fault.source, FaultSource::kAngle);
  EXPECT_EQ(fault.value, 40.0);
  EXPECT_EQ(rig.supervisor.reaction(), Reaction::kSs1);
}

TEST(SupervisorSensors, AChangeWithinMaxRateTimesTheTimeSinceTheLastChangeIsNoJump) {
  const SafetyConfig config = flexos_safety();
  SupervisorRig rig(config);
  const ActuatorCommand command = torque_command(1.0, 1.0);
  rig.run_flexos(kOnset, command);
  // The IMU held for 10 ticks, then moves by max_rate·10 ms + margin − a hair: no jump.
  const double allowed_deg = config.max_rate_dps * 0.010 + config.jump_margin_deg;
  const double base_deg = flexos_frame(kOnset - 1).arm[0].imu_q_deg;
  SensorFrame frame = flexos_frame(rig.tick);
  frame.arm[0].imu_q_deg = base_deg + allowed_deg - 1e-6;
  rig.step(frame, command);
  EXPECT_EQ(rig.supervisor.status().fault_count, 0);
  // The next change after one tick may only be max_rate·1 ms + margin.
  frame = flexos_frame(rig.tick);
  frame.arm[0].imu_q_deg = base_deg + allowed_deg + config.max_rate_dps * 0.001 + config.jump_margin_deg + 0.01;
  rig.step(frame, command);
  const FaultRecord fault = rig.only_fault();
  EXPECT_EQ(fault.code, FaultCode::kSensorJump);
  EXPECT_EQ(fault.tick, kOnset + 1);
}

TEST(SupervisorSensors, TheFirstReadingAfterConfigureOrClearIsNeverAJump) {
  SupervisorRig rig(flexos_safety());
  SensorFrame frame = flexos_frame(0);
  frame.arm[0].imu_q_deg = 170.0;  // anything, far from any earlier reading
  rig.step(frame, torque_command(0, 0));
  EXPECT_EQ(rig.supervisor.status().fault_count, 0);
  rig.supervisor.estop(rig.tick);
  ASSERT_TRUE(rig.supervisor.clear(rig.tick));
  frame = flexos_frame(rig.tick);
  frame.arm[0].imu_q_deg = -170.0;
  rig.step(frame, torque_command(0, 0));
  EXPECT_EQ(rig.supervisor.status().fault_count, 0);
}

TEST(SupervisorSensors, AFrozenImuIsNoFaultWhileTheEncodersSayTheArmStandsStill) {
  SupervisorRig rig(flexos_safety());
  const ActuatorCommand command = torque_command(1.0, 1.0);
  rig.run_flexos(kOnset, command);
  const double held_deg = reading_before_onset(0);
  for (int n = 0; n < 2000; ++n) {
    SensorFrame frame = flexos_frame(rig.tick);
    frame.arm[0].imu_q_deg = held_deg;
    frame.arm[0].motor_rad += 0.001 * std::sin(n * 0.01);  // encoder jitter well below frozen_motion_deg
    rig.step(frame, command);
  }
  EXPECT_EQ(rig.supervisor.status().fault_count, 0);
}

TEST(SupervisorSensors, StaleDataIsDetectedWithinTenMillisecondsOfTheMissedSample) {
  for (const bool trunk : {false, true}) {
    SCOPED_TRACE(trunk ? "back IMU" : "arm IMU");
    SupervisorRig rig(flexos_safety());
    const ActuatorCommand command = torque_command(3.0, 3.0);
    rig.run_flexos(kOnset, command);
    const SensorFrame before = flexos_frame(kOnset - 1);
    while (rig.supervisor.state() != SafetyState::kFault && rig.tick < kOnset + 100) {
      SensorFrame frame = flexos_frame(rig.tick);
      if (trunk) {
        frame.trunk_deg = before.trunk_deg;
        frame.trunk_rx_t_s = before.trunk_rx_t_s;
      } else {
        frame.arm[1].imu_q_deg = before.arm[1].imu_q_deg;
        frame.arm[1].angle_rx_t_s = before.arm[1].angle_rx_t_s;
      }
      rig.step(frame, command);
    }
    const FaultRecord fault = rig.only_fault();
    EXPECT_EQ(fault.code, FaultCode::kSensorStale);
    EXPECT_LE(fault.tick - kOnset, 10u);  // the missed sample was due at kOnset
  }
}

TEST(SupervisorSensors, ANanReadingLeavesTheAngleHistorySoTheNextGoodReadingIsJudgedAgainstTheLastGoodOne) {
  SupervisorRig rig(flexos_safety());
  const ActuatorCommand command = torque_command(0, 0, false);
  rig.run_flexos(kOnset, command);
  SensorFrame frame = flexos_frame(rig.tick);
  frame.arm[0].imu_q_deg = NAN;
  rig.step(frame, command);
  EXPECT_EQ(rig.only_fault().code, FaultCode::kSensorNan);
  EXPECT_TRUE(std::isnan(rig.only_fault().value));
  rig.run_flexos(20, command);  // finite again, within the rate allowance of the last good reading
  EXPECT_EQ(rig.supervisor.status().fault_count, 1);
}

}  // namespace
}  // namespace exo
