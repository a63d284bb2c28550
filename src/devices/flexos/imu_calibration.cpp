#include "src/devices/flexos/imu_calibration.hpp"

#include <charconv>
#include <cmath>
#include <cstring>

namespace exo {
namespace {

/// Appends text to a label buffer, truncating at kMaxLabelBytes; returns the new end.
char* append(char* at, char* end, const char* text) noexcept {
  while (*text != '\0' && at < end) *at++ = *text++;
  return at;
}

/// Appends a number with one decimal.
char* append(char* at, char* end, double value) noexcept {
  const std::to_chars_result result = std::to_chars(at, end, value, std::chars_format::fixed, 1);
  return result.ec == std::errc() ? result.ptr : at;
}

/// "<what> offset <value> deg beyond <bound>".
void offset_reason(std::array<char, kMaxLabelBytes + 1>* label, const char* what, double offset_deg,
                   double bound_deg) noexcept {
  label->fill('\0');
  char* at = label->data();
  char* end = label->data() + kMaxLabelBytes;
  at = append(at, end, what);
  at = append(at, end, " offset ");
  at = append(at, end, offset_deg);
  at = append(at, end, " deg beyond ");
  append(at, end, bound_deg);
}

/// "moving: <what> <rate> deg/s beyond <bound>".
void moving_reason(std::array<char, kMaxLabelBytes + 1>* label, const char* what, double rate_dps,
                   double bound_dps) noexcept {
  label->fill('\0');
  char* at = label->data();
  char* end = label->data() + kMaxLabelBytes;
  at = append(at, end, "moving: ");
  at = append(at, end, what);
  at = append(at, end, " ");
  at = append(at, end, rate_dps);
  at = append(at, end, " deg/s beyond ");
  at = append(at, end, bound_dps);
  append(at, end, " deg/s");
}

}  // namespace

void ImuCalibration::start(uint64_t ticks) noexcept {
  running_ = true;
  ticks_left_ = ticks < 1 ? 1 : ticks;
  count_ = 0;
  trunk_sum_deg_ = 0;
  arm_sum_deg_.fill(0);
  filtered_rate_dps_.fill(0);
}

void ImuCalibration::refuse(const char* reason) noexcept { finish(false, reason); }

ImuOffsets ImuCalibration::means() const noexcept {
  ImuOffsets mean;
  if (count_ == 0) return mean;
  const auto n = static_cast<double>(count_);
  mean.trunk_deg = trunk_sum_deg_ / n;
  for (size_t i = 0; i < arm_sum_deg_.size(); ++i) mean.arm_deg[i] = arm_sum_deg_[i] / n;
  return mean;
}

void ImuCalibration::finish(bool accepted, const char* reason) noexcept {
  running_ = false;
  outcome_.accepted = accepted;
  outcome_.measured = means();
  outcome_.label.fill('\0');
  append(outcome_.label.data(), outcome_.label.data() + kMaxLabelBytes, reason);
  if (accepted) {
    offsets_ = outcome_.measured;
    valid_ = true;
  }
}

bool ImuCalibration::push(const SensorFrame& frame, const ImuCalibrationConfig& config, double dt_s) noexcept {
  if (!running_) return false;
  bool readable = std::isfinite(frame.trunk_deg) && std::isfinite(frame.trunk_rate_dps);
  for (const ArmSensors& sensors : frame.arm)
    readable = readable && sensors.valid && std::isfinite(sensors.imu_q_deg) && std::isfinite(sensors.imu_rate_dps);
  if (!readable) {
    finish(false, "no reading");
    return true;
  }
  // First-order low-pass, exact for a rate held over the period: y += (1 - e^(-dt/τ))·(x - y).
  const double gain = config.motion_filter_s > 0 ? -std::expm1(-dt_s / config.motion_filter_s) : 1.0;
  const std::array<double, 1 + kArmCount> rates_dps = {frame.trunk_rate_dps, frame.arm[0].imu_rate_dps,
                                                       frame.arm[1].imu_rate_dps};
  static constexpr std::array<const char*, 1 + kArmCount> kNames = {"back IMU", "left arm IMU", "right arm IMU"};
  static_assert(index(Arm::kLeft) == 0 && index(Arm::kRight) == 1);
  double fastest_dps = -1;
  const char* fastest = kNames[0];
  for (size_t i = 0; i < rates_dps.size(); ++i) {
    filtered_rate_dps_[i] += gain * (rates_dps[i] - filtered_rate_dps_[i]);
    if (std::fabs(filtered_rate_dps_[i]) > fastest_dps) {
      fastest_dps = std::fabs(filtered_rate_dps_[i]);
      fastest = kNames[i];
    }
  }
  if (fastest_dps > config.motion_threshold_dps) {
    std::array<char, kMaxLabelBytes + 1> reason{};
    moving_reason(&reason, fastest, fastest_dps, config.motion_threshold_dps);
    finish(false, reason.data());
    return true;
  }
  trunk_sum_deg_ += frame.trunk_deg;
  for (size_t i = 0; i < arm_sum_deg_.size(); ++i) arm_sum_deg_[i] += frame.arm[i].imu_q_deg;
  ++count_;
  if (--ticks_left_ > 0) return false;
  const ImuOffsets mean = means();
  std::array<char, kMaxLabelBytes + 1> reason{};
  if (std::fabs(mean.trunk_deg) > config.max_trunk_offset_deg)
    offset_reason(&reason, "trunk", mean.trunk_deg, config.max_trunk_offset_deg);
  for (Arm arm : kArms) {
    const double offset_deg = mean.arm_deg[static_cast<size_t>(index(arm))];
    if (reason[0] != '\0' || std::fabs(offset_deg) <= config.max_arm_offset_deg) continue;
    offset_reason(&reason, arm == Arm::kLeft ? "left arm" : "right arm", offset_deg, config.max_arm_offset_deg);
  }
  if (reason[0] != '\0') finish(false, reason.data());
  else finish(true, "ok");
  return true;
}

}  // namespace exo
