// Closed loop: the real H-PULSE device on the simulated hardware, simulated clock.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "src/devices/hpulse/hpulse_device.hpp"
#include "src/hal/sim/sim_hal.hpp"
#include "tests/devices/record_sink.hpp"
#include "tests/devices/shipped_profile.hpp"

namespace exo {
namespace {

struct Loop {
  explicit Loop(uint64_t seed) : hal(seed) {}
  HpulseDevice device;
  SimHal hal;
  ParamTable params;
  VectorSink sink;
  uint64_t tick = 0;
  double dt_s = 0;
  std::vector<Sample> samples;  ///< one per tick

  /// Queued commands reach the device or the simulator at the start of a tick.
  void apply(const LoopCommand& command) {
    if (command.kind == CommandKind::kSetMode || command.kind == CommandKind::kSetLevel ||
        command.kind == CommandKind::kEnable || command.kind == CommandKind::kHome)
      device.apply(command);
    else
      hal.apply(command);
  }
  void run_for(double seconds) {
    const uint64_t end = tick + static_cast<uint64_t>(std::llround(seconds / dt_s));
    SensorFrame frame;
    for (; tick < end; ++tick) {
      hal.read(&frame);
      const ActuatorCommand command = device.update(frame, tick, dt_s, sink);
      hal.write(command);
      Sample sample;
      sample.tick = tick;
      sample.t_s = frame.t_s;
      device.fill(&sample);
      samples.push_back(sample);
    }
  }
  /// Time of the first sample at which `arm` reports `level`, or -1.
  double first_time_at_level(Arm arm, int level) const {
    for (const Sample& sample : samples)
      if (sample.arm[static_cast<size_t>(index(arm))].level == level) return sample.t_s;
    return -1;
  }
};

std::unique_ptr<Loop> started(const Profile& profile, uint64_t seed = 2022) {
  auto loop = std::make_unique<Loop>(seed);
  Status status = loop->device.configure(profile, &loop->params);
  EXPECT_TRUE(status.ok()) << status.message();
  status = loop->hal.configure(profile, &loop->params);
  EXPECT_TRUE(status.ok()) << status.message();
  loop->dt_s = 1.0 / profile.value("loop.rate_Hz");
  loop->samples.reserve(70000);
  LoopCommand enable;
  enable.kind = CommandKind::kEnable;
  enable.flag = true;
  loop->apply(enable);
  return loop;
}

LoopCommand mode(Mode m) {
  LoopCommand c;
  c.kind = CommandKind::kSetMode;
  c.mode = m;
  return c;
}

LoopCommand level(int l) {
  LoopCommand c;
  c.kind = CommandKind::kSetLevel;
  c.level = l;
  return c;
}

LoopCommand hold(double angle_deg) {
  LoopCommand c;
  c.kind = CommandKind::kSimHold;
  c.a = angle_deg;
  return c;
}

LoopCommand sine(double mean_deg, double amplitude_deg, double period_s) {
  LoopCommand c;
  c.kind = CommandKind::kSimSine;
  c.a = mean_deg;
  c.b = amplitude_deg;
  c.c = period_s;
  return c;
}

TEST(HpulseClosedLoop, StaticOverheadHoldReachesLevelSixAfterOneWindowAndTheSpindleTravel) {
  Profile profile = shipped_hpulse_profile();
  ASSERT_TRUE(profile.set("subject.transition_s", 0).ok());  // arms at 90 deg from the start
  auto loop = started(profile);
  loop->apply(mode(Mode::kAdaptive));
  loop->apply(hold(90.0));
  loop->run_for(40.0);
  const std::vector<WindowRecord> windows = loop->sink.windows();
  ASSERT_GE(windows.size(), 2u);
  EXPECT_EQ(windows[0].result.level, 6);
  EXPECT_EQ(windows[0].t_s, 6.0);
  // Level 6 is the nearest level once the spring passes 11 mm: 11 mm at 0.4 mm/s after
  // the first window closed at 6 s.
  const double expected_s = 6.0 + 11.0 / 0.4;
  for (Arm arm : kArms) {
    SCOPED_TRACE(std::string(arm_name(arm)));
    const double reached_s = loop->first_time_at_level(arm, 6);
    EXPECT_GE(reached_s, expected_s - 0.1);
    EXPECT_LE(reached_s, expected_s + 0.3);
    const ArmSample& last = loop->samples.back().arm[static_cast<size_t>(index(arm))];
    EXPECT_EQ(last.level_cmd, 6);
    EXPECT_NEAR(last.spring_mm, 12.0, 0.01);
    EXPECT_NEAR(last.tau_Nm, 6.0, 0.01);
  }
}

TEST(HpulseClosedLoop, FastFullSineStaysAtLevelZero) {
  auto loop = started(shipped_hpulse_profile());
  loop->apply(mode(Mode::kAdaptive));
  loop->apply(sine(65.0, 45.0, 0.75));  // 20..110 deg, peak speed about 377 deg/s
  loop->run_for(60.0);
  const std::vector<WindowRecord> windows = loop->sink.windows();
  ASSERT_EQ(windows.size(), 18u);  // windows close at 6, 12, ..., 54 s, both arms
  for (const WindowRecord& window : windows) {
    SCOPED_TRACE("window " + std::to_string(window.result.k) + " " + std::string(arm_name(window.arm)));
    EXPECT_EQ(window.result.level, 0);
    EXPECT_LT(window.result.A, 0.5);
  }
  for (const Sample& sample : loop->samples)
    for (const ArmSample& arm : sample.arm) ASSERT_EQ(arm.spring_mm, 0.0) << "tick " << sample.tick;
}

TEST(HpulseClosedLoop, FixedLevelFourIsReachedInAboutTwentySecondsAndHeld) {
  auto loop = started(shipped_hpulse_profile());
  loop->apply(mode(Mode::kFixed));
  loop->apply(level(4));
  loop->run_for(30.0);
  const double reached_s = loop->first_time_at_level(Arm::kLeft, 4);
  EXPECT_GE(reached_s, 7.0 / 0.4 - 0.1);  // nearest level 4 from 7 mm on
  EXPECT_LE(reached_s, 7.0 / 0.4 + 0.3);
  EXPECT_NEAR(loop->samples.back().arm[0].spring_mm, 8.0, 0.01);
  EXPECT_EQ(loop->samples.back().arm[1].level, 4);
}

TEST(HpulseClosedLoop, OffStopsTheSpindleWhereItIsWhileWindowsGoOn) {
  auto loop = started(shipped_hpulse_profile());
  loop->apply(mode(Mode::kFixed));
  loop->apply(level(6));
  loop->run_for(3.0);
  loop->apply(mode(Mode::kOff));
  loop->run_for(0.2);  // decelerates (0.4 mm/s at 5 mm/s^2: 0.08 s)
  const double stopped_mm = loop->samples.back().arm[0].spring_mm;
  EXPECT_GT(stopped_mm, 1.1);
  EXPECT_LT(stopped_mm, 1.3);
  loop->run_for(10.0);
  EXPECT_EQ(loop->samples.back().arm[0].spring_mm, stopped_mm);
  EXPECT_EQ(loop->sink.windows().size(), 4u);  // windows at 6 s and 12 s, both arms
}

bool same_bits(double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; }

/// Field by field (a Sample has padding bytes).
bool same_bits(const Sample& x, const Sample& y) {
  if (x.tick != y.tick || !same_bits(x.t_s, y.t_s) || x.mode != y.mode) return false;
  for (size_t i = 0; i < x.arm.size(); ++i) {
    const ArmSample &p = x.arm[i], &q = y.arm[i];
    if (!same_bits(p.theta_deg, q.theta_deg) || !same_bits(p.theta_dot_dps, q.theta_dot_dps) ||
        p.level_cmd != q.level_cmd || p.level != q.level || !same_bits(p.spring_mm, q.spring_mm) ||
        !same_bits(p.tau_Nm, q.tau_Nm))
      return false;
  }
  return true;
}

TEST(HpulseClosedLoop, SameSeedGivesIdenticalSamplesBitForBit) {
  auto run = [](uint64_t seed) {
    auto loop = started(shipped_hpulse_profile(), seed);
    loop->apply(mode(Mode::kAdaptive));
    loop->apply(sine(100.0, 10.0, 4.0));
    loop->run_for(15.0);
    return loop->samples;
  };
  const std::vector<Sample> a = run(7), b = run(7), c = run(8);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.size(), c.size());
  size_t differing = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_TRUE(same_bits(a[i], b[i])) << "tick " << i;
    if (!same_bits(a[i], c[i])) ++differing;
  }
  EXPECT_GT(differing, a.size() / 2);
}

}  // namespace
}  // namespace exo
