#include "src/hal/sim/sim_hal.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "src/devices/device.hpp"
#include "src/model/arm_model.hpp"
#include "src/model/arm_model_profile.hpp"
#include "src/model/spring_torque.hpp"
#include "tests/hal/sim/shipped_profile.hpp"

namespace exo {
namespace {

constexpr double kResolutionDeg = 360.0 / 16384;  // sensor.angle_resolution_deg

struct Rig {
  std::unique_ptr<SimHal> hal;
  ParamTable params;
};

std::unique_ptr<Rig> configured(uint64_t seed, const Profile& profile = shipped_hpulse_profile()) {
  auto rig = std::make_unique<Rig>();
  rig->hal = std::make_unique<SimHal>(seed);
  const Status status = rig->hal->configure(profile, &rig->params);
  EXPECT_TRUE(status.ok()) << status.message();
  return rig;
}

LoopCommand command(CommandKind kind, ArmMask arms = ArmMask::both()) {
  LoopCommand c;
  c.kind = kind;
  c.arms = arms;
  return c;
}

LoopCommand sine(double mean_deg, double amplitude_deg, double period_s) {
  LoopCommand c = command(CommandKind::kSimSine);
  c.a = mean_deg;
  c.b = amplitude_deg;
  c.c = period_s;
  return c;
}

LoopCommand hold(double angle_deg, ArmMask arms = ArmMask::both()) {
  LoopCommand c = command(CommandKind::kSimHold, arms);
  c.a = angle_deg;
  return c;
}

LoopCommand noise(bool on) {
  LoopCommand c = command(CommandKind::kSimNoise);
  c.flag = on;
  return c;
}

LoopCommand worn(bool on) {
  LoopCommand c = command(CommandKind::kSimWorn);
  c.flag = on;
  return c;
}

ActuatorCommand spindles_to(double target_mm, bool enabled = true) {
  ActuatorCommand c;
  for (ArmActuation& arm : c.arm) arm = {target_mm, enabled};
  return c;
}

/// Frames of a fixed scenario: a sine on both arms, spindles moving up.
std::vector<SensorFrame> scenario_frames(uint64_t seed) {
  auto rig = configured(seed);
  rig->hal->apply(sine(65.0, 45.0, 1.5));
  std::vector<SensorFrame> frames(3000);
  for (SensorFrame& frame : frames) {
    rig->hal->read(&frame);
    rig->hal->write(spindles_to(12.0));
  }
  return frames;
}

TEST(SimHal, SameSeedGivesIdenticalFramesBitForBit) {
  const std::vector<SensorFrame> a = scenario_frames(42), b = scenario_frames(42);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].t_s, b[i].t_s) << "tick " << i;
    for (size_t arm = 0; arm < a[i].arm.size(); ++arm) {
      ASSERT_EQ(std::memcmp(&a[i].arm[arm].theta_deg, &b[i].arm[arm].theta_deg, sizeof(double)), 0) << "tick " << i;
      ASSERT_EQ(std::memcmp(&a[i].arm[arm].spindle_mm, &b[i].arm[arm].spindle_mm, sizeof(double)), 0) << "tick " << i;
    }
  }
}

TEST(SimHal, DifferentSeedsGiveDifferentAngleReadings) {
  const std::vector<SensorFrame> a = scenario_frames(42), b = scenario_frames(43);
  int differing = 0;
  for (size_t i = 0; i < a.size(); ++i)
    if (a[i].arm[0].theta_deg != b[i].arm[0].theta_deg) ++differing;
  EXPECT_GT(differing, static_cast<int>(a.size()) / 2);
}

TEST(SimHal, ArmsHaveIndependentNoise) {
  const std::vector<SensorFrame> frames = scenario_frames(42);
  int differing = 0;
  for (const SensorFrame& frame : frames)
    if (frame.arm[0].theta_deg != frame.arm[1].theta_deg) ++differing;
  EXPECT_GT(differing, static_cast<int>(frames.size()) / 2);
}

TEST(SimHal, FrameTimeIsTheTickOverTheLoopRate) {
  auto rig = configured(1);
  SensorFrame frame;
  for (int tick = 0; tick < 2500; ++tick) {
    rig->hal->read(&frame);
    ASSERT_EQ(frame.t_s, tick / 1000.0);
    ASSERT_TRUE(frame.arm[0].valid && frame.arm[1].valid);
    rig->hal->write(spindles_to(0.0, false));
  }
}

TEST(SimHal, ReadingTwiceInOneTickGivesTheSameFrame) {
  auto rig = configured(5);
  SensorFrame first, second;
  rig->hal->read(&first);
  rig->hal->read(&second);
  EXPECT_EQ(first.arm[0].theta_deg, second.arm[0].theta_deg);
  EXPECT_EQ(first.arm[1].theta_deg, second.arm[1].theta_deg);
}

TEST(SimHal, StartsWithArmsDownAndSpindlesAtZero) {
  auto rig = configured(5);
  rig->hal->apply(noise(false));
  SensorFrame frame;
  rig->hal->read(&frame);
  for (const ArmSensors& arm : frame.arm) {
    EXPECT_EQ(arm.theta_deg, 0.0);
    EXPECT_EQ(arm.spindle_mm, 0.0);
  }
}

TEST(SimHal, WithNoiseOffReadsTheQuantisedTrueAngle) {
  auto rig = configured(5);
  rig->hal->apply(noise(false));
  rig->hal->apply(sine(70.0, 30.0, 2.0));
  SensorFrame frame;
  for (int tick = 0; tick < 3000; ++tick) {
    rig->hal->read(&frame);
    const double truth = rig->hal->true_angle_deg(Arm::kLeft);
    ASSERT_EQ(frame.arm[0].theta_deg, std::round(truth / kResolutionDeg) * kResolutionDeg) << "tick " << tick;
    rig->hal->write(spindles_to(0.0, false));
  }
}

TEST(SimHal, HoldMovesOnlyTheArmsInTheMask) {
  auto rig = configured(5);
  rig->hal->apply(noise(false));
  rig->hal->apply(hold(90.0, ArmMask::only(Arm::kRight)));
  for (int tick = 0; tick < 1000; ++tick) rig->hal->write(spindles_to(0.0, false));
  SensorFrame frame;
  rig->hal->read(&frame);
  EXPECT_EQ(frame.arm[index(Arm::kLeft)].theta_deg, 0.0);
  EXPECT_EQ(frame.arm[index(Arm::kRight)].theta_deg, 90.0);
}

TEST(SimHal, TraceWithOneColumnDrivesBothArms) {
  Trace trace;
  trace.t_s = {0.0, 1.0};
  trace.theta_deg[index(Arm::kLeft)] = {40.0, 40.0};
  auto rig = configured(5);
  rig->hal->apply(noise(false));
  LoopCommand c = command(CommandKind::kSimTrace);
  c.trace = &trace;
  rig->hal->apply(c);
  for (int tick = 0; tick < 1000; ++tick) rig->hal->write(spindles_to(0.0, false));
  EXPECT_NEAR(rig->hal->true_angle_deg(Arm::kLeft), 40.0, 1e-12);
  EXPECT_NEAR(rig->hal->true_angle_deg(Arm::kRight), 40.0, 1e-12);
}

TEST(SimHal, TraceUsesEachArmsOwnColumn) {
  Trace trace;
  trace.t_s = {0.0, 1.0};
  trace.theta_deg[index(Arm::kLeft)] = {40.0, 40.0};
  trace.theta_deg[index(Arm::kRight)] = {120.0, 120.0};
  auto rig = configured(5);
  LoopCommand c = command(CommandKind::kSimTrace);
  c.trace = &trace;
  rig->hal->apply(c);
  for (int tick = 0; tick < 1000; ++tick) rig->hal->write(spindles_to(0.0, false));
  EXPECT_NEAR(rig->hal->true_angle_deg(Arm::kLeft), 40.0, 1e-12);
  EXPECT_NEAR(rig->hal->true_angle_deg(Arm::kRight), 120.0, 1e-12);
}

TEST(SimHal, WriteMovesTheSpindlesOnePeriodPerCall) {
  auto rig = configured(5);
  for (int tick = 0; tick < 5000; ++tick) rig->hal->write(spindles_to(2.0));
  SensorFrame frame;
  rig->hal->read(&frame);
  EXPECT_EQ(rig->hal->tick(), 5000u);
  EXPECT_GT(frame.arm[0].spindle_mm, 1.8);
  EXPECT_LT(frame.arm[0].spindle_mm, 2.0);
  EXPECT_EQ(frame.arm[0].spindle_mm, frame.arm[1].spindle_mm);
}

TEST(SimHal, AloneRegistersItsOwnKeysAndTheEffortsKeysWithTheHalOwner) {
  auto rig = configured(5);
  const std::map<std::string, bool> expected_live = {
      {"spindle.speed_mm_per_s", true},      {"spindle.accel_mm_per_s2", true},
      {"spindle.quick_stop_mm_per_s2", true}, {"spindle.switch_band_mm", true},
      {"spindle.position_gain_1_per_s", true}, {"spindle.encoder_resolution_mm", true},
      {"sensor.angle_noise_deg", true},      {"sensor.angle_resolution_deg", true},
      {"subject.transition_s", true},        {"subject.angle_min_deg", false},
      {"subject.angle_max_deg", false},      {"subject.accel_step_s", true},
      {"subject.mass_kg", true},             {"subject.height_m", true},
      {"arm.upper_mass_fraction", true},     {"arm.forearm_mass_fraction", true},
      {"arm.hand_mass_fraction", true},      {"arm.upper_length_fraction", true},
      {"arm.forearm_length_fraction", true}, {"arm.hand_length_fraction", true},
      {"arm.upper_com_fraction", true},      {"arm.forearm_com_fraction", true},
      {"arm.hand_com_fraction", true},       {"arm.load_mass_fraction", true},
      {"arm.gravity_m_per_s2", true},        {"spring.peak_torque_min_Nm", true},
      {"spring.peak_torque_max_Nm", true},
  };
  std::map<std::string, bool> live;
  for (const ParamBinding& binding : rig->params.bindings()) {
    EXPECT_EQ(binding.owner, kHalOwner) << binding.key;
    live[binding.key] = binding.live;
  }
  EXPECT_EQ(live, expected_live);
}

TEST(SimHal, LiveNoiseChangeTakesEffectAfterParamChanged) {
  auto rig = configured(5);
  rig->hal->apply(hold(90.0));
  for (int tick = 0; tick < 1000; ++tick) rig->hal->write(spindles_to(0.0, false));
  const int key = rig->params.find("sensor.angle_noise_deg");
  ASSERT_GE(key, 0);
  rig->params.apply(key, 0.0);
  rig->hal->param_changed(key);
  SensorFrame frame;
  for (int tick = 0; tick < 100; ++tick) {
    rig->hal->read(&frame);
    ASSERT_EQ(frame.arm[0].theta_deg, 90.0);
    rig->hal->write(spindles_to(0.0, false));
  }
}

TEST(SimHal, WornOffLeavesTheSpringOutOfTheEffortAndOnPutsItBack) {
  const Profile profile = shipped_hpulse_profile();
  const double gravity_Nm = shoulder_gravity_torque_Nm(arm_model_config_from_profile(profile).value(),
                                                       anthropometry_from_profile(profile).value(), 90, 0, 0);
  SpringConfig spring;
  spring.range_mm = profile.value("spindle.range_mm");
  spring.peak_torque_min_Nm = profile.value("spring.peak_torque_min_Nm");
  spring.peak_torque_max_Nm = profile.value("spring.peak_torque_max_Nm");
  spring.shape_x_deg = profile.find_table("spring.shape")->x;
  spring.shape_y = profile.find_table("spring.shape")->y;
  const double pretension_mm = 3 * profile.value("spindle.mm_per_level");  // level 3
  auto rig = configured(5, profile);
  rig->hal->apply(hold(90.0));
  auto step = [&](int ticks) {
    for (int tick = 0; tick < ticks; ++tick) rig->hal->write(spindles_to(pretension_mm));
    SensorFrame frame;
    rig->hal->read(&frame);
    return frame;
  };
  const SensorFrame worn_frame = step(30000);  // the arm at 90 deg, the spindle at the pre-tension
  ASSERT_NEAR(rig->hal->true_spindle_mm(Arm::kLeft), pretension_mm, 1e-6);
  const double spring_Nm = spring_torque_Nm(spring, 90, rig->hal->true_spindle_mm(Arm::kLeft));
  ASSERT_GT(spring_Nm, 1.0) << "the spring must give a torque the test can see";
  for (size_t arm = 0; arm < 2; ++arm) EXPECT_NEAR(worn_frame.effort_Nm[arm], gravity_Nm - spring_Nm, 1e-9);
  const struct {
    const char* name;
    bool on;
  } cases[] = {{"sim worn off", false}, {"sim worn on", true}, {"sim worn off again", false}};
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    rig->hal->apply(worn(c.on));
    const SensorFrame frame = step(1);
    for (size_t arm = 0; arm < 2; ++arm) {
      SCOPED_TRACE("arm " + std::to_string(arm));
      const double expected_Nm = c.on ? gravity_Nm - spring_torque_Nm(spring, 90, rig->hal->true_spindle_mm(Arm::kLeft))
                                      : gravity_Nm;
      EXPECT_NEAR(frame.effort_Nm[arm], expected_Nm, 1e-9);
    }
  }
}

TEST(SimHal, CheckProfileRefusesBadValuesNamingTheKey) {
  const struct {
    const char* key;
    double value;
    const char* message_part;
  } cases[] = {
      {"spindle.position_gain_1_per_s", 20.0, "spindle.position_gain_1_per_s: gain * spindle.speed_mm_per_s = 8"},
      {"spindle.speed_mm_per_s", 1.0, "exceeds spindle.accel_mm_per_s2 = 5"},
      {"subject.angle_min_deg", 180.0, "subject.angle_min_deg: must be below subject.angle_max_deg"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.key);
    Profile profile = shipped_hpulse_profile();
    ASSERT_TRUE(profile.set(c.key, c.value).ok());
    const Status status = SimHal::check_profile(profile);
    ASSERT_FALSE(status.ok());
    EXPECT_NE(status.message().find(c.message_part), std::string::npos) << status.message();
    EXPECT_EQ(status.message().rfind(profile.source + ": ", 0), 0u) << status.message();
  }
}

TEST(SimHal, CheckProfileRefusesAMissingSharedKey) {
  Profile profile = shipped_hpulse_profile();
  profile.params.erase("spindle.range_mm");
  const Status status = SimHal::check_profile(profile);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("params.spindle.range_mm: missing"), std::string::npos) << status.message();
}

TEST(SimHal, FailedConfigureRegistersNothing) {
  Profile profile = shipped_hpulse_profile();
  ASSERT_TRUE(profile.set("spindle.position_gain_1_per_s", 50.0).ok());
  SimHal hal(1);
  ParamTable params;
  EXPECT_FALSE(hal.configure(profile, &params).ok());
  EXPECT_TRUE(params.bindings().empty());
}

TEST(SimHal, EveryFrameCarriesAFreshAngleTheSpindleSwitchesAndNoMissedCycles) {
  const Profile profile = shipped_hpulse_profile();
  const double band_mm = profile.value("spindle.switch_band_mm");
  const double range_mm = profile.value("spindle.range_mm");
  auto rig = configured(5, profile);
  rig->hal->apply(sine(65.0, 45.0, 1.5));
  int home_closed = 0, end_closed = 0;
  SensorFrame frame;
  for (int tick = 0; tick < 40000; ++tick) {
    const double true_mm = rig->hal->true_spindle_mm(Arm::kLeft);
    rig->hal->read(&frame);
    ASSERT_EQ(frame.arm[0].angle_rx_t_s, frame.t_s) << "tick " << tick;
    ASSERT_EQ(frame.arm[1].angle_rx_t_s, frame.t_s) << "tick " << tick;
    ASSERT_TRUE(frame.arm[0].spindle_sensor_ok && frame.arm[1].spindle_sensor_ok) << "tick " << tick;
    ASSERT_EQ(frame.arm[0].home_switch, true_mm <= band_mm) << "tick " << tick;
    ASSERT_EQ(frame.arm[0].end_switch, true_mm >= range_mm - band_mm) << "tick " << tick;
    ASSERT_EQ(frame.missed_cycles, 0u) << "tick " << tick;
    ASSERT_FALSE(frame.emergency_stopped) << "tick " << tick;
    home_closed += frame.arm[0].home_switch ? 1 : 0;
    end_closed += frame.arm[0].end_switch ? 1 : 0;
    rig->hal->write(spindles_to(range_mm));
  }
  EXPECT_GT(home_closed, 0);
  EXPECT_GT(end_closed, 0);
  EXPECT_LT(home_closed + end_closed, 40000);
}

TEST(SimHal, AnEmergencyStopQuickStopsTheSpindlesWhateverTheCommandUntilReleased) {
  auto rig = configured(5);
  SensorFrame frame;
  for (int tick = 0; tick < 2000; ++tick) rig->hal->write(spindles_to(8.0));
  ASSERT_NEAR(rig->hal->true_spindle_mm_per_s(Arm::kLeft), 0.4, 1e-12);
  rig->hal->emergency_stop();
  for (int tick = 0; tick < 1000; ++tick) {
    SCOPED_TRACE("tick " + std::to_string(tick));
    rig->hal->read(&frame);
    EXPECT_TRUE(frame.emergency_stopped);
    const double before_mm = rig->hal->true_spindle_mm(Arm::kLeft);
    rig->hal->write(spindles_to(8.0));
    if (tick >= 50) {  // at rest within 50 ms, and held
      for (Arm arm : kArms) EXPECT_EQ(rig->hal->true_spindle_mm_per_s(arm), 0.0);
      EXPECT_EQ(rig->hal->true_spindle_mm(Arm::kLeft), before_mm);
    }
  }
  rig->hal->release_emergency_stop();
  rig->hal->read(&frame);
  EXPECT_FALSE(frame.emergency_stopped);
  for (int tick = 0; tick < 100; ++tick) rig->hal->write(spindles_to(8.0));
  EXPECT_GT(rig->hal->true_spindle_mm_per_s(Arm::kLeft), 0.0);
}

TEST(SimHal, AQuickStopCommandBringsTheSpindleToRestWithin50MsAndHoldsItWhateverTheTarget) {
  for (const bool enabled : {true, false}) {
    SCOPED_TRACE(enabled ? "enabled" : "disabled");
    auto rig = configured(5);
    for (int tick = 0; tick < 2000; ++tick) rig->hal->write(spindles_to(8.0));
    ASSERT_GT(rig->hal->true_spindle_mm_per_s(Arm::kLeft), 0.39);
    ActuatorCommand command = spindles_to(8.0, enabled);
    command.arm[index(Arm::kLeft)].spindle_quick_stop = true;
    for (int tick = 0; tick < 50; ++tick) rig->hal->write(command);
    EXPECT_EQ(rig->hal->true_spindle_mm_per_s(Arm::kLeft), 0.0);
    EXPECT_GT(rig->hal->true_spindle_mm_per_s(Arm::kRight), enabled ? 0.39 : -1.0);
    const double held_mm = rig->hal->true_spindle_mm(Arm::kLeft);
    for (int tick = 0; tick < 2000; ++tick) rig->hal->write(command);
    EXPECT_EQ(rig->hal->true_spindle_mm(Arm::kLeft), held_mm);
  }
}

TEST(SimHal, TamperLeavesTheCommandAlone) {
  auto rig = configured(5);
  rig->hal->apply(sine(65.0, 45.0, 1.5));
  ActuatorCommand command = spindles_to(3.5);
  command.arm[1].motor_torque_Nm = 1.25;
  const ActuatorCommand original = command;
  for (int tick = 0; tick < 100; ++tick) {
    SensorFrame frame;
    rig->hal->read(&frame);
    rig->hal->tamper(&command);
    ASSERT_EQ(std::memcmp(&command, &original, sizeof command), 0) << "tick " << tick;
    rig->hal->write(command);
  }
}

TEST(SimHal, CheckProfileRefusesANonPositiveQuickStopOrSwitchBand) {
  for (const char* key : {"spindle.quick_stop_mm_per_s2", "spindle.switch_band_mm"}) {
    SCOPED_TRACE(key);
    Profile profile = shipped_hpulse_profile();
    profile.params.at(key).value = 0;
    const Status status = SimHal::check_profile(profile);
    ASSERT_FALSE(status.ok());
    EXPECT_NE(status.message().find(std::string(key) + ": must be positive"), std::string::npos) << status.message();
  }
}

}  // namespace
}  // namespace exo
