#pragma once
/// \file
/// A safety supervisor driven tick by tick with synthetic frames, as the control loop
/// drives it (check_inputs, then finalize), and the nominal readings of both devices.
#include <gtest/gtest.h>

#include <cstdint>

#include "src/safety/safety_config.hpp"
#include "src/safety/supervisor.hpp"
#include "tests/devices/flexos_shipped_profile.hpp"
#include "tests/devices/shipped_profile.hpp"

namespace exo {

/// The supervisor's thresholds of a profile (a refused profile fails the test).
inline SafetyConfig safety_config(const Profile& profile) {
  const Result<SafetyConfig> config = safety_config_from_profile(profile);
  EXPECT_TRUE(config.ok()) << config.status().message();
  return config.value();
}
inline SafetyConfig flexos_safety() { return safety_config(shipped_flexos_profile()); }
inline SafetyConfig hpulse_safety() { return safety_config(shipped_hpulse_profile()); }

/// Loop ticks per sample of the 100 Hz Flexos IMUs in the 1 kHz loop.
inline constexpr uint64_t kImuTicks = 10;

/// Flexos readings of tick `tick` at `rate_Hz`: both arm IMUs and the back IMU
/// deliver a new, slowly rising angle every kImuTicks ticks (stamped at their sample
/// time), the encoders stand still, the drive answered this cycle and its current
/// agrees with the (zero) deflection.
inline SensorFrame flexos_frame(uint64_t tick, double rate_Hz = 1000) {
  SensorFrame frame;
  frame.t_s = static_cast<double>(tick) / rate_Hz;
  const uint64_t sample = tick / kImuTicks;
  const double sample_t_s = static_cast<double>(sample * kImuTicks) / rate_Hz;
  for (int i = 0; i < kArmCount; ++i) {
    ArmSensors& arm = frame.arm[static_cast<size_t>(i)];
    arm.imu_q_deg = 30.0 + i + 0.01 * static_cast<double>(sample);
    arm.imu_rate_dps = 1.0;
    arm.angle_rx_t_s = sample_t_s;
    arm.motor_rad = 0.5;
    arm.deflection_rad = 0.0;
    arm.current_A = 0.0;
    arm.drive_rx_t_s = frame.t_s;
  }
  frame.trunk_deg = 5.0 + 0.01 * static_cast<double>(sample);
  frame.trunk_rate_dps = 1.0;
  frame.trunk_rx_t_s = sample_t_s;
  return frame;
}

/// H-PULSE readings of tick `tick`: the angle sensors deliver every tick (a slowly
/// rising angle), both spindles stand at `spindle_mm` with their sensors ok and no
/// switch closed.
inline SensorFrame hpulse_frame(uint64_t tick, double spindle_mm = 5.0, double rate_Hz = 1000) {
  SensorFrame frame;
  frame.t_s = static_cast<double>(tick) / rate_Hz;
  for (int i = 0; i < kArmCount; ++i) {
    ArmSensors& arm = frame.arm[static_cast<size_t>(i)];
    arm.theta_deg = 30.0 + i + 0.001 * static_cast<double>(tick);
    arm.angle_rx_t_s = frame.t_s;
    arm.spindle_mm = spindle_mm;
  }
  return frame;
}

/// A Flexos command: each arm's motor torque, motors enabled.
inline ActuatorCommand torque_command(double left_Nm, double right_Nm, bool motors_enabled = true) {
  ActuatorCommand command;
  command.arm[0].motor_torque_Nm = left_Nm;
  command.arm[1].motor_torque_Nm = right_Nm;
  for (ArmActuation& arm : command.arm) arm.motor_enabled = motors_enabled;
  return command;
}

/// An H-PULSE command: both spindles driven to `target_mm`.
inline ActuatorCommand spindle_command(double target_mm, bool spindle_enabled = true) {
  ActuatorCommand command;
  for (ArmActuation& arm : command.arm) {
    arm.spindle_target_mm = target_mm;
    arm.spindle_enabled = spindle_enabled;
  }
  return command;
}

/// The supervisor in a loop: each step is one tick (check_inputs, the device's
/// command, finalize), with the device's enabled/homing flags as the test sets them.
struct SupervisorRig {
  Supervisor supervisor;
  uint64_t tick = 0;
  uint64_t clock_overruns = 0;
  bool device_enabled = true;
  bool device_homing = false;
  SensorFrame conditioned;  ///< the last frame as the device saw it (after check_inputs)

  explicit SupervisorRig(const SafetyConfig& config) { supervisor.configure(config); }

  const SafetyConfig& config() const { return supervisor.config(); }

  /// One tick; returns what Hal::write() gets.
  ActuatorCommand step(SensorFrame frame, const ActuatorCommand& command) {
    supervisor.check_inputs(&frame, tick, clock_overruns);
    conditioned = frame;
    const ActuatorCommand out = supervisor.finalize(frame, command, tick, device_enabled, device_homing);
    ++tick;
    return out;
  }
  /// Flexos: `ticks` nominal ticks with a constant command; returns the last output.
  ActuatorCommand run_flexos(uint64_t ticks, const ActuatorCommand& command) {
    ActuatorCommand out;
    for (uint64_t n = 0; n < ticks; ++n) out = step(flexos_frame(tick), command);
    return out;
  }
  /// H-PULSE: `ticks` nominal ticks with a constant command; returns the last output.
  ActuatorCommand run_hpulse(uint64_t ticks, const ActuatorCommand& command, double spindle_mm = 5.0) {
    ActuatorCommand out;
    for (uint64_t n = 0; n < ticks; ++n) out = step(hpulse_frame(tick, spindle_mm), command);
    return out;
  }
  /// The only fault latched so far (fails the test unless exactly one).
  FaultRecord only_fault() const {
    const SafetyStatus& status = supervisor.status();
    EXPECT_EQ(status.fault_count, 1);
    return status.faults[0];
  }
};

/// True when both arms are in STO (0 N·m, motor off).
inline bool is_sto(const ActuatorCommand& out) {
  for (const ArmActuation& arm : out.arm)
    if (arm.motor_enabled || arm.motor_torque_Nm != 0.0) return false;
  return true;
}

/// True when both spindles are in HOLD (quick stop, not enabled).
inline bool is_hold(const ActuatorCommand& out) {
  for (const ArmActuation& arm : out.arm)
    if (!arm.spindle_quick_stop || arm.spindle_enabled) return false;
  return true;
}

}  // namespace exo
