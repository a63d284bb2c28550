#include "src/hal/sim/spindle_sim.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "src/hal/sim/sim_config.hpp"
#include "tests/hal/sim/shipped_profile.hpp"

namespace exo {
namespace {

struct Spindle {
  SpindleSim sim;
  double dt_s = 0;
};

/// A spindle at rest at 0 mm, with the shipped profile's constants.
Spindle shipped_spindle() {
  const Result<SimConfig> config = sim_config_from_profile(shipped_hpulse_profile());
  EXPECT_TRUE(config.ok()) << config.status().message();
  Spindle spindle;
  spindle.sim.set_config(config->spindle);
  spindle.sim.reset(0.0);
  spindle.dt_s = 1.0 / config->loop_rate_Hz;
  return spindle;
}

/// Simulated seconds until the position stays within `tolerance_mm` of the target.
double time_to_reach_s(Spindle* spindle, double target_mm, double tolerance_mm, double limit_s) {
  const long steps = std::lround(limit_s / spindle->dt_s);
  for (long n = 1; n <= steps; ++n) {
    spindle->sim.step(target_mm, true, spindle->dt_s);
    if (std::fabs(spindle->sim.position_mm() - target_mm) <= tolerance_mm) return n * spindle->dt_s;
  }
  return limit_s;
}

constexpr double kToleranceMm = 0.01;

TEST(SpindleSim, FullRangeFromLevelZeroToSixTakesAboutThirtySeconds) {
  Spindle spindle = shipped_spindle();
  const double t_s = time_to_reach_s(&spindle, 12.0, kToleranceMm, 60.0);
  EXPECT_GE(t_s, 29.5);
  EXPECT_LE(t_s, 31.0);
}

TEST(SpindleSim, OneLevelChangeTakesAboutFiveSeconds) {
  const struct {
    double from_mm, to_mm;
  } cases[] = {{0.0, 2.0}, {6.0, 8.0}, {12.0, 10.0}, {4.0, 2.0}};
  for (const auto& c : cases) {
    SCOPED_TRACE(std::to_string(c.from_mm) + " -> " + std::to_string(c.to_mm) + " mm");
    Spindle spindle = shipped_spindle();
    spindle.sim.reset(c.from_mm);
    const double t_s = time_to_reach_s(&spindle, c.to_mm, kToleranceMm, 20.0);
    EXPECT_GE(t_s, 4.8);
    EXPECT_LE(t_s, 5.5);
  }
}

TEST(SpindleSim, RetargetingDuringAMoveKeepsTheVelocitySmoothAndDoesNotOvershoot) {
  const struct {
    double start_mm, first_mm, retarget_after_s, final_mm;
  } cases[] = {
      {0.0, 12.0, 5.0, 1.0},    // reverse while moving up
      {0.0, 12.0, 5.0, 4.0},    // stop earlier, same direction
      {12.0, 0.0, 3.0, 10.0},   // reverse while moving down
      {0.0, 12.0, 0.05, 0.0},   // reverse while still accelerating
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(std::to_string(c.start_mm) + " -> " + std::to_string(c.first_mm) + " -> " +
                 std::to_string(c.final_mm) + " mm");
    Spindle spindle = shipped_spindle();
    spindle.sim.reset(c.start_mm);
    const double max_change = 5.0 * spindle.dt_s * (1 + 1e-9);  // spindle.accel_mm_per_s2 · dt
    const long retarget_step = std::lround(c.retarget_after_s / spindle.dt_s);
    const long steps = std::lround(40.0 / spindle.dt_s);
    double previous_velocity = 0;
    double approach_direction = 0;  // +1 / -1 once the spindle heads for the final target
    for (long n = 0; n < steps; ++n) {
      spindle.sim.step(n < retarget_step ? c.first_mm : c.final_mm, true, spindle.dt_s);
      const double position = spindle.sim.position_mm();
      const double velocity = spindle.sim.velocity_mm_per_s();
      ASSERT_LE(std::fabs(velocity - previous_velocity), max_change) << "step " << n;
      previous_velocity = velocity;
      if (n < retarget_step) continue;
      if (approach_direction == 0 && velocity * (c.final_mm - position) > 0)
        approach_direction = c.final_mm > position ? 1.0 : -1.0;
      if (approach_direction != 0) {
        ASSERT_LE((position - c.final_mm) * approach_direction, 1e-9) << "overshoot at step " << n;
      }
    }
    EXPECT_NE(approach_direction, 0.0);
    EXPECT_NEAR(spindle.sim.position_mm(), c.final_mm, 1e-6);
  }
}

TEST(SpindleSim, DisabledItDeceleratesAtTheAccelerationLimitAndHolds) {
  Spindle spindle = shipped_spindle();
  for (int n = 0; n < 2000; ++n) spindle.sim.step(12.0, true, spindle.dt_s);
  ASSERT_NEAR(spindle.sim.velocity_mm_per_s(), 0.4, 1e-12);
  const double decel_per_step = 5.0 * spindle.dt_s;  // spindle.accel_mm_per_s2 · dt
  double previous = spindle.sim.velocity_mm_per_s();
  int steps_to_rest = 0;
  while (spindle.sim.velocity_mm_per_s() > 0) {
    spindle.sim.step(12.0, false, spindle.dt_s);
    EXPECT_NEAR(previous - spindle.sim.velocity_mm_per_s(), std::min(decel_per_step, previous), 1e-12);
    previous = spindle.sim.velocity_mm_per_s();
    ASSERT_LT(++steps_to_rest, 1000);
  }
  EXPECT_NEAR(steps_to_rest, 80, 1);  // 0.4 mm/s at 5 mm/s^2, 1 ms steps
  const double held_mm = spindle.sim.position_mm();
  for (int n = 0; n < 5000; ++n) spindle.sim.step(12.0, false, spindle.dt_s);
  EXPECT_EQ(spindle.sim.position_mm(), held_mm);
  EXPECT_EQ(spindle.sim.velocity_mm_per_s(), 0.0);
}

TEST(SpindleSim, StaysWithinItsTravelWhateverTheTarget) {
  const double targets_mm[] = {-5.0, 40.0, std::nan("")};
  for (double target_mm : targets_mm) {
    SCOPED_TRACE("target " + std::to_string(target_mm));
    Spindle spindle = shipped_spindle();
    spindle.sim.reset(6.0);
    for (int n = 0; n < 40000; ++n) {
      spindle.sim.step(target_mm, true, spindle.dt_s);
      ASSERT_GE(spindle.sim.position_mm(), 0.0);
      ASSERT_LE(spindle.sim.position_mm(), 12.0);
    }
    const double expected_mm = std::isnan(target_mm) ? 6.0 : std::clamp(target_mm, 0.0, 12.0);
    EXPECT_NEAR(spindle.sim.position_mm(), expected_mm, 1e-6);
  }
}

TEST(SpindleSim, EncoderReadsThePositionInWholeQuanta) {
  Spindle spindle = shipped_spindle();
  for (int n = 0; n < 1234; ++n) spindle.sim.step(12.0, true, spindle.dt_s);
  const double quantum_mm = 0.001;  // spindle.encoder_resolution_mm
  const double counts = spindle.sim.encoder_mm() / quantum_mm;
  EXPECT_NEAR(counts, std::round(counts), 1e-6);
  EXPECT_LE(std::fabs(spindle.sim.encoder_mm() - spindle.sim.position_mm()), quantum_mm / 2 + 1e-12);
  EXPECT_NE(spindle.sim.encoder_mm(), spindle.sim.position_mm());
}

TEST(SpindleSim, AQuickStopDeceleratesAtTheQuickStopRateToRestAndHolds) {
  Spindle spindle = shipped_spindle();
  for (int n = 0; n < 2000; ++n) spindle.sim.step(12.0, true, spindle.dt_s);
  ASSERT_NEAR(spindle.sim.velocity_mm_per_s(), 0.4, 1e-12);
  const double decel_per_step = 100.0 * spindle.dt_s;  // spindle.quick_stop_mm_per_s2 · dt
  double previous = spindle.sim.velocity_mm_per_s();
  int steps_to_rest = 0;
  while (spindle.sim.velocity_mm_per_s() > 0) {
    spindle.sim.quick_stop(spindle.dt_s);
    EXPECT_NEAR(previous - spindle.sim.velocity_mm_per_s(), std::min(decel_per_step, previous), 1e-12);
    previous = spindle.sim.velocity_mm_per_s();
    ASSERT_LT(++steps_to_rest, 1000);
  }
  EXPECT_NEAR(steps_to_rest, 4, 1);  // 0.4 mm/s at 100 mm/s^2, 1 ms steps
  const double held_mm = spindle.sim.position_mm();
  for (int n = 0; n < 1000; ++n) spindle.sim.quick_stop(spindle.dt_s);
  EXPECT_EQ(spindle.sim.position_mm(), held_mm);
  EXPECT_EQ(spindle.sim.velocity_mm_per_s(), 0.0);
}

TEST(SpindleSim, AStallKeepsThePositionAndStopsTheVelocity) {
  Spindle spindle = shipped_spindle();
  for (int n = 0; n < 1000; ++n) spindle.sim.step(12.0, true, spindle.dt_s);
  const double stalled_mm = spindle.sim.position_mm();
  ASSERT_GT(spindle.sim.velocity_mm_per_s(), 0.0);
  spindle.sim.stall();
  EXPECT_EQ(spindle.sim.position_mm(), stalled_mm);
  EXPECT_EQ(spindle.sim.velocity_mm_per_s(), 0.0);
}

TEST(SpindleSim, ABlockCannotBePassedFromTheSideTheSpindleIsOnAndLeavesTheOtherWayFree) {
  const struct {
    double start_mm, block_mm, toward_mm, away_mm;
  } cases[] = {{0.0, 3.0, 12.0, 1.0}, {10.0, 6.0, 0.0, 11.0}};
  for (const auto& c : cases) {
    SCOPED_TRACE(std::to_string(c.start_mm) + " mm, block at " + std::to_string(c.block_mm) + " mm");
    Spindle spindle = shipped_spindle();
    spindle.sim.reset(c.start_mm);
    spindle.sim.set_block(c.block_mm);
    for (int n = 0; n < 30000; ++n) {
      spindle.sim.step(c.toward_mm, true, spindle.dt_s);
      ASSERT_LE((spindle.sim.position_mm() - c.block_mm) * (c.toward_mm - c.block_mm), 0.0) << "step " << n;
    }
    EXPECT_EQ(spindle.sim.position_mm(), c.block_mm);
    EXPECT_EQ(spindle.sim.velocity_mm_per_s(), 0.0);
    EXPECT_TRUE(spindle.sim.end_switch());
    for (int n = 0; n < 40000; ++n) spindle.sim.step(c.away_mm, true, spindle.dt_s);
    EXPECT_NEAR(spindle.sim.position_mm(), c.away_mm, 1e-3);
    EXPECT_FALSE(spindle.sim.end_switch());
    spindle.sim.set_block(NAN);
    for (int n = 0; n < 40000; ++n) spindle.sim.step(c.toward_mm, true, spindle.dt_s);
    EXPECT_NEAR(spindle.sim.position_mm(), c.toward_mm, 1e-3) << "the block is gone";
  }
}

TEST(SpindleSim, TheSwitchesCloseWithinTheBandOfEachEnd) {
  const struct {
    double position_mm;
    bool home, end;
  } cases[] = {{0.0, true, false},  {0.05, true, false}, {0.051, false, false}, {6.0, false, false},
               {11.949, false, false}, {11.951, false, true}, {12.0, false, true}};  // band 0.05 mm, range 12 mm
  for (const auto& c : cases) {
    SCOPED_TRACE(std::to_string(c.position_mm) + " mm");
    Spindle spindle = shipped_spindle();
    spindle.sim.reset(c.position_mm);
    EXPECT_EQ(spindle.sim.home_switch(), c.home);
    EXPECT_EQ(spindle.sim.end_switch(), c.end);
  }
}

}  // namespace
}  // namespace exo
