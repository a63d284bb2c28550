// Nominal use: realistic noisy signals never trip a detector, and the motor
// encoder's turn roll-over is unwrapped without a fault or a torque spike.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <numbers>
#include <string>

#include "src/core/rng.hpp"
#include "tests/safety/supervisor_rig.hpp"

namespace exo {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kRadPerDeg = kPi / 180;
constexpr uint64_t kSixtySeconds = 60'000;  // ticks at 1 kHz

/// A shoulder sine between −5 and 95 deg whose peak rate is 300 deg/s.
struct ShoulderSine {
  double mean_deg = 45;
  double amplitude_deg = 50;
  double omega_rad_per_s = 300.0 / 50.0;  // peak rate / amplitude
  double angle_deg(double t_s) const { return mean_deg + amplitude_deg * std::sin(omega_rad_per_s * t_s); }
  double rate_dps(double t_s) const { return amplitude_deg * omega_rad_per_s * std::cos(omega_rad_per_s * t_s); }
};

double quantize(double value, double step) { return std::round(value / step) * step; }

TEST(SupervisorNominal, NoisyFlexosSignalsFor60SecondsTripNothingAndEveryCommandPasses) {
  const Profile profile = shipped_flexos_profile();
  const SafetyConfig config = safety_config(profile);
  const double kj = config.stiffness_Nm_per_rad;
  const double kt = config.torque_constant_Nm_per_A;
  const double encoder_step_rad = profile.value("drive.encoder_resolution_rad");
  const double deflection_step_rad = profile.value("sea.deflection_resolution_rad");
  const double arm_offset_deg = profile.value("imu.arm_mounting_offset_deg");
  const double trunk_offset_deg = profile.value("imu.trunk_mounting_offset_deg");
  const double latency_s = profile.value("imu.latency_samples") / profile.value("imu.rate_Hz");
  // The raw single-turn encoder reads the motor angle plus this, modulo one turn: the
  // sine carries it across the roll-over again and again.
  const double encoder_offset_rad = config.encoder_range_rad - 0.5;

  SupervisorRig rig(config);
  Rng rng(42);
  const ShoulderSine arm;
  ShoulderSine trunk;
  trunk.mean_deg = 10;
  trunk.amplitude_deg = 15;
  trunk.omega_rad_per_s = 1.0;
  std::array<double, kArmCount> imu_deg{}, imu_rate_dps{};
  double trunk_deg = 0, trunk_rate_dps = 0, sample_t_s = 0;
  double previous_unwrapped_rad[kArmCount] = {};
  int rollovers = 0;
  double previous_raw_rad = 0;

  for (uint64_t tick = 0; tick < kSixtySeconds; ++tick) {
    const double t_s = static_cast<double>(tick) / config.loop_rate_Hz;
    if (tick % kImuTicks == 0) {  // the 100 Hz IMUs deliver (what they saw `latency_s` ago)
      sample_t_s = t_s;
      for (int i = 0; i < kArmCount; ++i) {
        imu_deg[static_cast<size_t>(i)] = arm.angle_deg(t_s - latency_s) + arm_offset_deg + 0.1 * rng.gaussian();
        imu_rate_dps[static_cast<size_t>(i)] = arm.rate_dps(t_s - latency_s) + 0.5 + 0.3 * rng.gaussian();
      }
      trunk_deg = trunk.angle_deg(t_s - latency_s) + trunk_offset_deg + 0.1 * rng.gaussian();
      trunk_rate_dps = trunk.rate_dps(t_s - latency_s) + 0.5 + 0.3 * rng.gaussian();
    }
    const double torque_Nm = 2.0 + 4.0 * std::sin(2 * kPi * 0.5 * t_s);
    SensorFrame frame;
    frame.t_s = t_s;
    for (int i = 0; i < kArmCount; ++i) {
      ArmSensors& s = frame.arm[static_cast<size_t>(i)];
      const double gamma_rad = 2 * std::asin(torque_Nm / kj);
      s.imu_q_deg = imu_deg[static_cast<size_t>(i)];
      s.imu_rate_dps = imu_rate_dps[static_cast<size_t>(i)];
      s.angle_rx_t_s = sample_t_s;
      const double motor_rad = arm.angle_deg(t_s) * kRadPerDeg + gamma_rad + encoder_offset_rad;
      s.motor_rad = quantize(std::fmod(motor_rad, config.encoder_range_rad), encoder_step_rad);
      s.deflection_rad = quantize(gamma_rad, deflection_step_rad);
      s.current_A = torque_Nm / kt + 0.05 * rng.gaussian();
      s.drive_rx_t_s = t_s;
    }
    frame.trunk_deg = trunk_deg;
    frame.trunk_rate_dps = trunk_rate_dps;
    frame.trunk_rx_t_s = sample_t_s;
    if (tick > 0 && std::fabs(frame.arm[0].motor_rad - previous_raw_rad) > kPi) ++rollovers;
    previous_raw_rad = frame.arm[0].motor_rad;

    const ActuatorCommand command = torque_command(torque_Nm, -torque_Nm);
    const ActuatorCommand out = rig.step(frame, command);
    ASSERT_EQ(rig.supervisor.status().fault_count, 0) << "false trip at tick " << tick << ": "
                                                      << fault_code_name(rig.supervisor.status().faults[0].code);
    ASSERT_EQ(rig.supervisor.state(), SafetyState::kEnabled);
    ASSERT_EQ(out.arm[0].motor_torque_Nm, torque_Nm);
    ASSERT_EQ(out.arm[1].motor_torque_Nm, -torque_Nm);
    ASSERT_TRUE(out.arm[0].motor_enabled && out.arm[1].motor_enabled);
    for (int i = 0; i < kArmCount; ++i) {
      const double unwrapped_rad = rig.conditioned.arm[static_cast<size_t>(i)].motor_rad;
      if (tick > 0) {
        ASSERT_LT(std::fabs(unwrapped_rad - previous_unwrapped_rad[i]), 0.02) << "tick " << tick;
      }
      previous_unwrapped_rad[i] = unwrapped_rad;
    }
  }
  EXPECT_GT(rollovers, 10);  // the test did exercise the unwrap
  EXPECT_EQ(rig.supervisor.status().clamp_cycles, 0u);
}

TEST(SupervisorNominal, NoisyHpulseSignalsAndSpindleMovesFor60SecondsTripNothing) {
  const Profile profile = shipped_hpulse_profile();
  const SafetyConfig config = safety_config(profile);
  const double resolution_mm = profile.value("spindle.encoder_resolution_mm");
  const double switch_band_mm = profile.value("spindle.switch_band_mm");
  const double gain_per_s = profile.value("spindle.position_gain_1_per_s");
  const double dt_s = 1.0 / config.loop_rate_Hz;
  SupervisorRig rig(config);
  Rng rng(7);
  const ShoulderSine shoulder;
  // A level every 4 s: 0, 2, ..., 12 mm (both ends of travel) and back.
  const double levels_mm[] = {0, 2, 4, 6, 8, 10, 12, 10, 8, 6, 4, 2, 0, 6, 12};
  double position_mm = 0, speed_mm_per_s = 0;
  for (uint64_t tick = 0; tick < kSixtySeconds; ++tick) {
    const double t_s = static_cast<double>(tick) * dt_s;
    const double target_mm = levels_mm[(tick / 4000) % std::size(levels_mm)];
    // The spindle servo: position-controlled, speed- and acceleration-limited.
    const double wanted = std::clamp(gain_per_s * (target_mm - position_mm), -config.spindle_speed_mm_per_s,
                                     config.spindle_speed_mm_per_s);
    const double accel_mm_per_s2 = profile.value("spindle.accel_mm_per_s2");
    speed_mm_per_s += std::clamp(wanted - speed_mm_per_s, -accel_mm_per_s2 * dt_s, accel_mm_per_s2 * dt_s);
    position_mm = std::clamp(position_mm + speed_mm_per_s * dt_s, 0.0, config.spindle_range_mm);
    SensorFrame frame;
    frame.t_s = t_s;
    for (int i = 0; i < kArmCount; ++i) {
      ArmSensors& s = frame.arm[static_cast<size_t>(i)];
      s.theta_deg = shoulder.angle_deg(t_s) + 0.1 * rng.gaussian();
      s.angle_rx_t_s = t_s;
      s.spindle_mm = quantize(position_mm, resolution_mm);
      s.home_switch = position_mm <= switch_band_mm;
      s.end_switch = position_mm >= config.spindle_range_mm - switch_band_mm;
    }
    const ActuatorCommand out = rig.step(frame, spindle_command(target_mm));
    ASSERT_EQ(rig.supervisor.status().fault_count, 0) << "false trip at tick " << tick << ": "
                                                      << fault_code_name(rig.supervisor.status().faults[0].code);
    ASSERT_EQ(rig.supervisor.state(), SafetyState::kEnabled);
    ASSERT_TRUE(out.arm[0].spindle_enabled && !out.arm[0].spindle_quick_stop);
    ASSERT_EQ(out.arm[1].spindle_target_mm, target_mm);
  }
}

struct RolloverCase {
  std::string name;
  double turns;  ///< the raw reading steps by this many turns at the roll-over
};

TEST(SupervisorNominal, AMotorEncoderRollOverIsUnwrappedWithoutFaultOrTorqueSpike) {
  const SafetyConfig config = flexos_safety();
  const double range_rad = config.encoder_range_rad;
  for (const RolloverCase& c : {RolloverCase{"down one turn", -1}, RolloverCase{"up one turn", 1},
                                RolloverCase{"up two turns (encoder_wrap magnitude 2)", 2}}) {
    SCOPED_TRACE(c.name);
    SupervisorRig rig(config);
    const ActuatorCommand command = torque_command(4.0, -4.0);
    for (uint64_t n = 0; n < 400; ++n) {
      SensorFrame frame = flexos_frame(rig.tick);
      const double motor_rad = 6.0 + 0.002 * static_cast<double>(n);  // 2 rad/s, continuous
      frame.arm[0].motor_rad = motor_rad + (n >= 200 ? c.turns * range_rad : 0.0);
      frame.arm[1].motor_rad = motor_rad;
      const ActuatorCommand out = rig.step(frame, command);
      EXPECT_NEAR(rig.conditioned.arm[0].motor_rad, motor_rad, 1e-9) << "n " << n;
      EXPECT_NEAR(rig.conditioned.arm[1].motor_rad, motor_rad, 1e-9) << "n " << n;
      EXPECT_EQ(out.arm[0].motor_torque_Nm, 4.0) << "n " << n;
      EXPECT_EQ(out.arm[1].motor_torque_Nm, -4.0) << "n " << n;
    }
    EXPECT_EQ(rig.supervisor.status().fault_count, 0);
  }
}

TEST(SupervisorNominal, TheUnwrappedMotorAngleStaysContinuousAcrossClear) {
  const SafetyConfig config = flexos_safety();
  SupervisorRig rig(config);
  const double range_rad = config.encoder_range_rad;
  // The raw reading runs across the roll-over (6.28 → 0) before and after a clear.
  auto raw_at = [&](uint64_t n) { return std::fmod(6.0 + 0.005 * static_cast<double>(n), range_rad); };
  double previous_rad = 0;
  for (uint64_t n = 0; n < 3000; ++n) {
    if (n == 1000) {
      rig.supervisor.estop(rig.tick);
    }
    rig.device_enabled = n != 1100 && n != 1101;  // the loop disabled the device; enable after clear
    SensorFrame frame = flexos_frame(rig.tick);
    for (ArmSensors& arm : frame.arm) arm.motor_rad = raw_at(n);
    rig.step(frame, torque_command(1.0, 1.0));
    if (n == 1100) {
      ASSERT_TRUE(rig.supervisor.clear(rig.tick));
    }
    const double unwrapped_rad = rig.conditioned.arm[0].motor_rad;
    if (n > 0) {
      EXPECT_NEAR(unwrapped_rad - previous_rad, 0.005, 1e-9) << "n " << n;
    }
    previous_rad = unwrapped_rad;
  }
  EXPECT_EQ(rig.supervisor.state(), SafetyState::kEnabled);
  EXPECT_EQ(rig.supervisor.status().faults_total, 1u);  // the estop only
}

}  // namespace
}  // namespace exo
