#include "src/offline/tracking_delay.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace exo {
namespace {

struct Series {
  std::vector<double> desired, measured;
};

/// desired = amplitude·sin(2π·f·t), measured the same `lag_s` later, `seconds` long.
Series sine(double amplitude_Nm, double frequency_Hz, double lag_s, double dt_s, double seconds) {
  Series s;
  for (double t = 0; t < seconds; t += dt_s) {
    s.desired.push_back(amplitude_Nm * std::sin(2 * std::numbers::pi * frequency_Hz * t));
    s.measured.push_back(amplitude_Nm * std::sin(2 * std::numbers::pi * frequency_Hz * (t - lag_s)));
  }
  return s;
}

TEST(TrackingDelay, FindsTheLagOfTheMeasuredTorqueWithinAFractionOfASample) {
  struct Case {
    double lag_s, dt_s;
  };
  const Case cases[] = {{0.045, 0.01}, {0.1, 0.01}, {0.0, 0.01}, {-0.03, 0.01}, {0.045, 0.005},
                        {0.237, 0.002}};
  for (const Case& c : cases) {
    SCOPED_TRACE("lag " + std::to_string(c.lag_s) + " s, dt " + std::to_string(c.dt_s) + " s");
    const Series s = sine(3, 0.4, c.lag_s, c.dt_s, 10);
    const auto delay = tracking_delay_s(s.desired, s.measured, c.dt_s);
    ASSERT_TRUE(delay.has_value());
    EXPECT_NEAR(*delay, c.lag_s, 0.1 * c.dt_s);
  }
}

TEST(TrackingDelay, GivesNothingWhenTheDesiredTorqueDoesNotVary) {
  const Series small = sine(0.2, 0.4, 0.05, 0.01, 10);  // std dev 0.14 N·m < 0.25
  EXPECT_FALSE(tracking_delay_s(small.desired, small.measured, 0.01).has_value());
  const std::vector<double> flat(1000, 5.0);
  EXPECT_FALSE(tracking_delay_s(flat, flat, 0.01).has_value());
}

TEST(TrackingDelay, GivesNothingForSeriesShorterThanTheLagRange) {
  const Series s = sine(3, 1, 0.05, 0.01, 1.0);  // 100 samples < 2·50 + 1
  EXPECT_FALSE(tracking_delay_s(s.desired, s.measured, 0.01).has_value());
  const Series longer = sine(3, 1, 0.05, 0.01, 1.02);  // 102 samples
  EXPECT_TRUE(tracking_delay_s(longer.desired, longer.measured, 0.01).has_value());
}

TEST(TrackingDelay, RefusesMismatchedSeriesAndABadStep) {
  const Series s = sine(3, 0.4, 0.05, 0.01, 10);
  std::vector<double> shorter = s.measured;
  shorter.pop_back();
  EXPECT_FALSE(tracking_delay_s(s.desired, shorter, 0.01).has_value());
  EXPECT_FALSE(tracking_delay_s(s.desired, s.measured, 0).has_value());
}

}  // namespace
}  // namespace exo
