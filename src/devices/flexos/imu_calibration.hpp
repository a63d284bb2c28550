#pragma once
/// \file
/// Calibration of the three Flexos IMUs while the subject stands still, upright, arms
/// hanging down: over the averaging time the mean back IMU inclination becomes the
/// trunk offset and each arm IMU's mean angle its zero (the reading at 0 deg). It is
/// refused as soon as an IMU rate, low-passed (first order, time constant
/// `calibration.motion_filter_s`, starting from 0 deg/s), exceeds the motion threshold
/// ("moving: left arm IMU 7.2 deg/s beyond 5.0 deg/s", the fastest of the three): the
/// rate of sway and tremor averages out, a movement does not. Refused
/// ("no reading") on an invalid or non-finite reading, and refused when an offset
/// exceeds its plausibility bound ("trunk offset 31.0 deg beyond 15.0",
/// "left arm offset ..."). A refusal leaves the previous offsets as they were.
#include <array>
#include <cstdint>

#include "src/core/arm.hpp"
#include "src/core/sensor_frame.hpp"
#include "src/devices/flexos/flexos_device_config.hpp"
#include "src/telemetry/records.hpp"

namespace exo {

/// The offsets a calibration removes.
struct ImuOffsets {
  double trunk_deg = 0;                         ///< back IMU reading of an upright trunk, deg
  std::array<double, kArmCount> arm_deg{};      ///< arm IMU reading of an arm hanging down, deg
};

/// How a finished calibration ended: label "ok" or the refusal, and the offsets it
/// measured (the means so far for a refusal).
struct ImuCalibrationOutcome {
  bool accepted = false;
  std::array<char, kMaxLabelBytes + 1> label{};
  ImuOffsets measured;
};

class ImuCalibration {
 public:
  /// Starts averaging for `ticks` loop cycles (at least 1), dropping a calibration in
  /// progress. Real-time safe.
  void start(uint64_t ticks) noexcept;
  /// Ends a calibration in progress as refused with `reason` (truncated to
  /// kMaxLabelBytes); the outcome is available from outcome(). Real-time safe.
  void refuse(const char* reason) noexcept;
  /// Adds one cycle's readings while running; returns true when this cycle ended the
  /// calibration (accepted or refused), after which outcome() tells how and, when
  /// accepted, offsets() holds the new offsets. `dt_s` is the time since the last
  /// cycle (the loop period). Real-time safe.
  bool push(const SensorFrame& frame, const ImuCalibrationConfig& config, double dt_s) noexcept;

  bool running() const noexcept { return running_; }
  /// True once a calibration was accepted (stays true across later refusals).
  bool valid() const noexcept { return valid_; }
  const ImuOffsets& offsets() const noexcept { return offsets_; }
  const ImuCalibrationOutcome& outcome() const noexcept { return outcome_; }

 private:
  void finish(bool accepted, const char* reason) noexcept;
  ImuOffsets means() const noexcept;

  bool running_ = false;
  bool valid_ = false;
  uint64_t ticks_left_ = 0;
  uint64_t count_ = 0;
  double trunk_sum_deg_ = 0;
  std::array<double, kArmCount> arm_sum_deg_{};
  /// The low-passed rates, deg/s: the back IMU's, then each arm's.
  std::array<double, 1 + kArmCount> filtered_rate_dps_{};
  ImuOffsets offsets_;
  ImuCalibrationOutcome outcome_;
};

}  // namespace exo
