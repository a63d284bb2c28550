#include "src/devices/flexos/imu_calibration.hpp"

#include <gtest/gtest.h>

#include <string>

namespace exo {
namespace {

constexpr double kDt_s = 0.001;

ImuCalibrationConfig config(double filter_s) {
  ImuCalibrationConfig c;
  c.seconds = 1;
  c.motion_threshold_dps = 5;
  c.motion_filter_s = filter_s;
  c.max_trunk_offset_deg = 15;
  c.max_arm_offset_deg = 20;
  return c;
}

/// A still subject whose gyros read `rate_dps` on the chosen IMU (0: back, 1: left,
/// 2: right), the others 0.
SensorFrame frame(int imu, double rate_dps) {
  SensorFrame f;
  f.trunk_deg = 2;
  f.trunk_rate_dps = imu == 0 ? rate_dps : 0;
  for (int i = 0; i < kArmCount; ++i) {
    f.arm[static_cast<size_t>(i)].valid = true;
    f.arm[static_cast<size_t>(i)].imu_q_deg = 5;
    f.arm[static_cast<size_t>(i)].imu_rate_dps = imu == i + 1 ? rate_dps : 0;
  }
  return f;
}

/// Runs a 1 s calibration (1000 cycles) with `rate_dps(cycle)` on one IMU.
template <class Rate>
ImuCalibrationOutcome calibrate(const ImuCalibrationConfig& c, int imu, Rate&& rate_dps) {
  ImuCalibration calibration;
  calibration.start(1000);
  for (int cycle = 0; cycle < 2000; ++cycle)
    if (calibration.push(frame(imu, rate_dps(cycle)), c, kDt_s)) break;
  EXPECT_FALSE(calibration.running());
  return calibration.outcome();
}

std::string label(const ImuCalibrationOutcome& outcome) { return outcome.label.data(); }

TEST(ImuCalibration, GyroJitterOfAStillSubjectIsNotMotionOnceLowPassed) {
  // ±8 deg/s flipping every 10 ms (a 100 Hz IMU's held samples): sway and tremor.
  const auto jitter = [](int cycle) { return (cycle / 10) % 2 == 0 ? 8.0 : -8.0; };
  const ImuCalibrationOutcome filtered = calibrate(config(0.1), 2, jitter);
  EXPECT_TRUE(filtered.accepted) << label(filtered);
  EXPECT_EQ(label(filtered), "ok");
  EXPECT_DOUBLE_EQ(filtered.measured.trunk_deg, 2);
  // Without the filter every raw sample counts, and the first one refuses.
  const ImuCalibrationOutcome raw = calibrate(config(0), 2, jitter);
  EXPECT_FALSE(raw.accepted);
  EXPECT_EQ(label(raw), "moving: right arm IMU 8.0 deg/s beyond 5.0 deg/s");
}

TEST(ImuCalibration, ASteadyMovementIsRefusedNamingTheIMUWithinAFewTimeConstants) {
  const ImuCalibrationConfig c = config(0.1);
  struct Case {
    int imu;
    const char* name;
  };
  for (const Case& k : {Case{0, "back IMU"}, Case{1, "left arm IMU"}, Case{2, "right arm IMU"}}) {
    SCOPED_TRACE(k.name);
    ImuCalibration calibration;
    calibration.start(1000);
    int ended_at = -1;
    for (int cycle = 0; cycle < 1000 && ended_at < 0; ++cycle)
      if (calibration.push(frame(k.imu, -10.0), c, kDt_s)) ended_at = cycle;
    // 10 deg/s through a 0.1 s low-pass passes 5 deg/s at t = 0.1·ln 2 = 69 ms.
    EXPECT_GE(ended_at, 65);
    EXPECT_LE(ended_at, 72);
    const std::string text = label(calibration.outcome());
    EXPECT_FALSE(calibration.outcome().accepted);
    EXPECT_EQ(text.rfind(std::string("moving: ") + k.name + " 5.0 deg/s beyond 5.0 deg/s", 0), 0u) << text;
  }
}

TEST(ImuCalibration, EachCalibrationStartsItsFilterFromRest) {
  const ImuCalibrationConfig c = config(0.1);
  ImuCalibration calibration;
  calibration.start(1000);
  for (int cycle = 0; cycle < 50; ++cycle) ASSERT_FALSE(calibration.push(frame(1, 9.0), c, kDt_s));
  calibration.start(1000);  // a new request drops the one in progress and its filter state
  bool ended = false;
  for (int cycle = 0; cycle < 1000 && !ended; ++cycle) ended = calibration.push(frame(1, 0.0), c, kDt_s);
  EXPECT_TRUE(ended);
  EXPECT_TRUE(calibration.outcome().accepted) << label(calibration.outcome());
}

}  // namespace
}  // namespace exo
