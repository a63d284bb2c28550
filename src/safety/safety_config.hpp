#pragma once
/// \file
/// The supervisor's thresholds and the profile keys they come from (`safety.*`, plus
/// a few device keys it reads). Every threshold is a profile value with its unit,
/// range and doc (profiles/*.json); the cross-key checks below refuse a profile whose
/// values contradict each other, naming the key.
#include <string_view>

#include "src/config/param_table.hpp"
#include "src/config/profile.hpp"
#include "src/core/status.hpp"

namespace exo {

enum class SafetyDevice : uint8_t { kHpulse, kFlexos };

struct SafetyConfig {
  SafetyDevice device = SafetyDevice::kHpulse;
  double loop_rate_Hz = 0;           ///< `loop.rate_Hz` (read), Hz

  // sensors (both devices)
  double stale_s = 0;                ///< `safety.stale_s`: an angle reading older than this is stale, s
  double max_rate_dps = 0;           ///< `safety.max_rate_dps`: fastest physical shoulder (and trunk) rate, deg/s
  double jump_margin_deg = 0;        ///< `safety.jump_margin_deg`: allowance over max_rate·Δt (noise, quantum), deg

  // Flexos sensors
  double frozen_s = 0;               ///< `safety.frozen_s`: an IMU angle unchanged this long ...
  double frozen_motion_deg = 0;      ///< `safety.frozen_motion_deg`: ... while the encoders moved this much, deg
  double imu_angle_range_deg = 0;    ///< `imu.angle_range_deg` (read): the IMU saturates at ±this, deg
  double imu_rate_range_dps = 0;     ///< `imu.rate_range_dps` (read): the IMU rate saturates at ±this, deg/s
  double encoder_range_rad = 0;      ///< `safety.encoder_range_rad`: one turn of the motor encoder's raw reading, rad

  // Flexos torque path
  double torque_cap_Nm = 0;          ///< `safety.torque_cap_Nm`: final clamp of the motor torque, N·m
  double current_cap_A = 0;          ///< `safety.current_cap_A`: final clamp of the current τm / KT, A
  double clamp_s = 0;                ///< `safety.clamp_s`: the clamp active this long latches clamp_active, s
  double overcurrent_A = 0;          ///< `safety.overcurrent_A`: measured current above this ..., A
  double overcurrent_s = 0;          ///< `safety.overcurrent_s`: ... this long latches overcurrent, s
  double drive_timeout_s = 0;        ///< `safety.drive_timeout_s`: no drive answer this long, s
  double plausibility_Nm = 0;        ///< `safety.plausibility_Nm`: |KT·I − τj| (filtered) above this ..., N·m
  double plausibility_s = 0;         ///< `safety.plausibility_s`: ... this long latches sea_plausibility, s
  double plausibility_filter_s = 0;  ///< `safety.plausibility_filter_s`: time constant of both filters, s
  double ss1_ramp_s = 0;             ///< `safety.ss1_ramp_s`: SS1 ramp to 0 N·m, s (≤ 0.25 s, safety.md)
  double peak_torque_Nm = 0;         ///< `drive.peak_torque_Nm` (read), N·m
  double torque_constant_Nm_per_A = 0;  ///< `drive.torque_constant_Nm_per_A` (read), N·m/A
  double stiffness_Nm_per_rad = 0;   ///< `sea.stiffness_Nm_per_rad` (read): τj = kj·sin(γ/2)

  // H-PULSE spindle
  double stall_s = 0;                ///< `safety.stall_s`: no progress this long while commanded to move, s
  double stall_progress_mm = 0;      ///< `safety.stall_progress_mm`: what counts as progress, mm
  double stall_tolerance_mm = 0;     ///< `safety.stall_tolerance_mm`: closer to the target counts as arrived, mm
  double endstop_tolerance_mm = 0;   ///< `safety.endstop_tolerance_mm`: a switch may close this far from its end, mm
  double spindle_range_mm = 0;       ///< `spindle.range_mm` (read), mm
  double spindle_speed_mm_per_s = 0; ///< `spindle.speed_mm_per_s` (read), mm/s

  // timing (both)
  double overrun_burst_count = 0;    ///< `safety.overrun_burst_count`: this many overruns ...
  double overrun_window_s = 0;       ///< `safety.overrun_window_s`: ... within this window latch overrun_burst, s
  double watchdog_timeout_s = 0;     ///< `safety.watchdog_timeout_s`: no tick for this long (wall time) cuts the torque, s

  // flight recorder (both)
  double recorder_before_s = 0;      ///< `safety.recorder_before_s`: full-rate history kept before a fault, s
  double recorder_after_s = 0;       ///< `safety.recorder_after_s`: full rate after it, s

  /// Ticks of a duration at the loop rate (at least 1). Real-time safe.
  uint64_t ticks(double seconds) const noexcept;
};

/// Registers the `safety.*` keys of the device (owner kRuntimeOwner; none is live:
/// thresholds change only with a profile load). Not real-time.
void register_safety_params(SafetyConfig* config, ParamTable* table, int owner);

/// Reads and validates; cross-key checks: torque_cap ≤ drive.peak_torque_Nm,
/// current_cap·KT ≤ drive.peak_torque_Nm, overcurrent_A > current_cap_A,
/// ss1_ramp_s ≤ 0.25 s, stale_s above one loop period, stall_progress below
/// stall speed·stall_s, endstop tolerance below the spindle range. Messages start
/// with the profile source and the key. Not real-time.
Result<SafetyConfig> safety_config_from_profile(const Profile& profile);

}  // namespace exo
