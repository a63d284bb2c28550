#include "src/devices/hpulse/hpulse_device.hpp"

#include <gtest/gtest.h>

#include <map>
#include <memory>
#include <string>

#include "tests/devices/record_sink.hpp"
#include "tests/devices/shipped_profile.hpp"

namespace exo {
namespace {

constexpr double kDt_s = 0.001;  // loop.rate_Hz = 1000

struct Rig {
  HpulseDevice device;
  ParamTable params;
  VectorSink sink;
  uint64_t tick = 0;

  /// Runs `ticks` cycles with the same readings; returns the last command.
  ActuatorCommand run(uint64_t ticks, const SensorFrame& frame) {
    ActuatorCommand command;
    for (uint64_t n = 0; n < ticks; ++n, ++tick) command = device.update(frame, tick, kDt_s, sink);
    return command;
  }
  Sample sample() const {
    Sample s;
    device.fill(&s);
    return s;
  }
};

std::unique_ptr<Rig> configured(const Profile& profile = shipped_hpulse_profile()) {
  auto rig = std::make_unique<Rig>();
  const Status status = rig->device.configure(profile, &rig->params);
  EXPECT_TRUE(status.ok()) << status.message();
  LoopCommand enable;
  enable.kind = CommandKind::kEnable;
  enable.flag = true;
  rig->device.apply(enable);  // the tests below assist; the disabled device has its own tests
  return rig;
}

SensorFrame frame(double left_deg, double right_deg, double spindle_mm = 0.0) {
  SensorFrame f;
  f.arm[index(Arm::kLeft)] = {left_deg, spindle_mm, true};
  f.arm[index(Arm::kRight)] = {right_deg, spindle_mm, true};
  return f;
}

LoopCommand set_mode(Mode mode) {
  LoopCommand c;
  c.kind = CommandKind::kSetMode;
  c.mode = mode;
  return c;
}

LoopCommand set_level(int level, ArmMask arms = ArmMask::both()) {
  LoopCommand c;
  c.kind = CommandKind::kSetLevel;
  c.level = level;
  c.arms = arms;
  return c;
}

TEST(HpulseDevice, IsNamedHpulse) { EXPECT_STREQ(HpulseDevice().name(), "hpulse"); }

TEST(HpulseDevice, StartsOffWithIdleSpindlesHoldingWhereTheyAre) {
  auto rig = configured();
  const ActuatorCommand command = rig->run(1, frame(0.0, 0.0, 5.3));
  for (const ArmActuation& arm : command.arm) {
    EXPECT_FALSE(arm.spindle_enabled);
    EXPECT_EQ(arm.spindle_target_mm, 5.3);
  }
  const Sample sample = rig->sample();
  EXPECT_EQ(sample.mode, Mode::kOff);
  EXPECT_EQ(rig->device.mode(), Mode::kOff);
  EXPECT_EQ(sample.arm[0].level_cmd, 0);
}

TEST(HpulseDevice, SetModeSwitchesTheModeItReports) {
  auto rig = configured();
  for (Mode mode : {Mode::kFixed, Mode::kAdaptive, Mode::kOff}) {
    SCOPED_TRACE(mode_name(mode));
    rig->device.apply(set_mode(mode));
    EXPECT_EQ(rig->device.mode(), mode);
    EXPECT_EQ(rig->sample().mode, mode);
  }
}

TEST(HpulseDevice, FixedModeDrivesEachArmToItsLevel) {
  for (int level = 0; level <= 6; ++level) {
    SCOPED_TRACE("level " + std::to_string(level));
    auto rig = configured();
    rig->device.apply(set_mode(Mode::kFixed));
    rig->device.apply(set_level(level));
    const ActuatorCommand command = rig->run(1, frame(0.0, 0.0));
    for (const ArmActuation& arm : command.arm) {
      EXPECT_TRUE(arm.spindle_enabled);
      EXPECT_EQ(arm.spindle_target_mm, 2.0 * level);
    }
    EXPECT_EQ(rig->sample().arm[1].level_cmd, level);
  }
}

TEST(HpulseDevice, SetLevelChangesOnlyTheArmsInTheMask) {
  auto rig = configured();
  rig->device.apply(set_mode(Mode::kFixed));
  rig->device.apply(set_level(3, ArmMask::only(Arm::kRight)));
  const ActuatorCommand command = rig->run(1, frame(0.0, 0.0));
  EXPECT_EQ(command.arm[index(Arm::kLeft)].spindle_target_mm, 0.0);
  EXPECT_EQ(command.arm[index(Arm::kRight)].spindle_target_mm, 6.0);
}

TEST(HpulseDevice, SetLevelIsIgnoredOutsideFixedMode) {
  for (Mode mode : {Mode::kOff, Mode::kAdaptive}) {
    SCOPED_TRACE(mode_name(mode));
    auto rig = configured();
    rig->device.apply(set_mode(mode));
    rig->device.apply(set_level(5));
    rig->run(1, frame(0.0, 0.0));
    EXPECT_EQ(rig->sample().arm[0].level_cmd, 0);
  }
}

TEST(HpulseDevice, SetLevelIsClampedToTheLevelRangeAsALastGuard) {
  auto rig = configured();
  rig->device.apply(set_mode(Mode::kFixed));
  rig->device.apply(set_level(9));
  EXPECT_EQ(rig->run(1, frame(0.0, 0.0)).arm[0].spindle_target_mm, 12.0);
  rig->device.apply(set_level(-2));
  EXPECT_EQ(rig->run(1, frame(0.0, 0.0)).arm[0].spindle_target_mm, 0.0);
}

TEST(HpulseDevice, WindowRecordsArePushedAtTheTickTheWindowCloses) {
  auto rig = configured();
  rig->run(12001, frame(90.0, 30.0));
  const std::vector<WindowRecord> windows = rig->sink.windows();
  ASSERT_EQ(windows.size(), 4u);
  // 100 Hz samples at ticks 0, 10, ...; the pair of sample 599 is complete at sample 600.
  const struct {
    uint64_t tick;
    double t_s;
    Arm arm;
    uint64_t k;
  } expected[] = {{6000, 6.0, Arm::kLeft, 0}, {6000, 6.0, Arm::kRight, 0},
                  {12000, 12.0, Arm::kLeft, 1}, {12000, 12.0, Arm::kRight, 1}};
  for (size_t i = 0; i < windows.size(); ++i) {
    SCOPED_TRACE("record " + std::to_string(i));
    EXPECT_EQ(windows[i].tick, expected[i].tick);
    EXPECT_EQ(windows[i].t_s, expected[i].t_s);
    EXPECT_EQ(windows[i].arm, expected[i].arm);
    EXPECT_EQ(windows[i].result.k, expected[i].k);
  }
  EXPECT_NEAR(windows[0].result.features.gamma_deg, 90.0, 1e-9);
  EXPECT_EQ(windows[0].result.level, 6);
  EXPECT_EQ(windows[1].result.level, 0);  // 30 deg: w_stat = 0
}

TEST(HpulseDevice, AdaptiveModeCommandsTheAlgorithmsLevelWhenAWindowCloses) {
  auto rig = configured();
  rig->device.apply(set_mode(Mode::kAdaptive));
  ActuatorCommand command = rig->run(6000, frame(90.0, 0.0));
  EXPECT_EQ(command.arm[0].spindle_target_mm, 0.0);  // no window closed yet
  EXPECT_TRUE(command.arm[0].spindle_enabled);
  command = rig->run(1, frame(90.0, 0.0));
  EXPECT_EQ(command.arm[index(Arm::kLeft)].spindle_target_mm, 12.0);
  EXPECT_EQ(command.arm[index(Arm::kRight)].spindle_target_mm, 0.0);
  EXPECT_EQ(rig->sample().arm[index(Arm::kLeft)].level_cmd, 6);
}

TEST(HpulseDevice, OffModeRunsTheAlgorithmButLeavesTheCommandedLevel) {
  auto rig = configured();
  const ActuatorCommand command = rig->run(6001, frame(90.0, 90.0));
  EXPECT_EQ(rig->sink.windows().size(), 2u);
  EXPECT_EQ(rig->sink.windows()[0].result.level, 6);
  EXPECT_EQ(rig->sample().arm[0].level_cmd, 0);
  EXPECT_FALSE(command.arm[0].spindle_enabled);
}

TEST(HpulseDevice, EnteringFixedKeepsTheCommandedLevel) {
  auto rig = configured();
  rig->device.apply(set_mode(Mode::kAdaptive));
  rig->run(6001, frame(90.0, 90.0));
  rig->device.apply(set_mode(Mode::kFixed));
  const ActuatorCommand command = rig->run(7000, frame(0.0, 0.0));  // a window of arms down
  EXPECT_EQ(rig->sink.windows().size(), 4u);
  EXPECT_EQ(rig->sink.windows()[3].result.level, 0);
  EXPECT_EQ(command.arm[0].spindle_target_mm, 12.0);
  EXPECT_EQ(rig->sample().arm[0].level_cmd, 6);
}

TEST(HpulseDevice, FillReportsAngleVelocityLevelsSpringAndTorque) {
  auto rig = configured();
  rig->run(1, frame(90.0, 45.0, 7.2));
  rig->run(10, frame(91.0, 45.0, 7.2));  // second algorithm sample at tick 10
  const Sample sample = rig->sample();
  const ArmSample& left = sample.arm[index(Arm::kLeft)];
  EXPECT_EQ(left.theta_deg, 91.0);
  EXPECT_NEAR(left.theta_dot_dps, 100.0, 1e-9);  // 1 deg in 0.01 s (first, one-sided difference)
  EXPECT_EQ(left.level, 4);                      // 7.2 mm is nearest to level 4 (8 mm)
  EXPECT_EQ(left.spring_mm, 7.2);
  const double peak_Nm = 4.5 + 1.5 * 7.2 / 12;  // linear in pre-tension
  const double shape_91 = 1 - (1 - 0.9659) / 15;  // between the table's 90 and 105 deg points
  EXPECT_NEAR(left.tau_Nm, shape_91 * peak_Nm, 1e-9);
  const ArmSample& right = sample.arm[index(Arm::kRight)];
  EXPECT_NEAR(right.tau_Nm, 0.7071 * peak_Nm, 1e-9);
  EXPECT_EQ(right.theta_dot_dps, 0.0);
}

TEST(HpulseDevice, InvalidReadingReportsAnUnknownLevelAndKeepsTheLastValues) {
  auto rig = configured();
  rig->run(1, frame(60.0, 60.0, 4.0));
  SensorFrame lost = frame(170.0, 170.0, 11.0);
  lost.arm[index(Arm::kLeft)].valid = false;
  rig->run(1, lost);
  const Sample sample = rig->sample();
  EXPECT_EQ(sample.arm[index(Arm::kLeft)].level, -1);
  EXPECT_EQ(sample.arm[index(Arm::kLeft)].theta_deg, 60.0);
  EXPECT_EQ(sample.arm[index(Arm::kLeft)].spring_mm, 4.0);
  EXPECT_EQ(sample.arm[index(Arm::kRight)].level, 6);
  rig->run(1, frame(60.0, 60.0, 4.0));
  EXPECT_EQ(rig->sample().arm[index(Arm::kLeft)].level, 2);
}

TEST(HpulseDevice, LiveAlgoChangeRestartsTheCurrentWindow) {
  auto rig = configured();
  rig->run(3000, frame(90.0, 90.0));
  const int key = rig->params.find("algo.sigma_min_deg");
  ASSERT_GE(key, 0);
  rig->params.apply(key, 12.0);
  rig->device.param_changed(key);
  rig->run(9000, frame(90.0, 90.0));
  const std::vector<WindowRecord> windows = rig->sink.windows();
  ASSERT_FALSE(windows.empty());
  // The new window's first pair is sample 299 (complete at tick 3000); its 600th,
  // sample 898, is complete at sample 899 = tick 8990.
  EXPECT_EQ(windows[0].tick, 8990u);
  EXPECT_EQ(windows[0].result.k, 0u);
}

TEST(HpulseDevice, LiveSpringChangeKeepsTheWindowAndChangesTheTorque) {
  auto rig = configured();
  rig->run(3000, frame(90.0, 90.0, 12.0));
  const int key = rig->params.find("spring.peak_torque_max_Nm");
  ASSERT_GE(key, 0);
  rig->params.apply(key, 7.0);
  rig->device.param_changed(key);
  rig->run(3001, frame(90.0, 90.0, 12.0));
  ASSERT_FALSE(rig->sink.windows().empty());
  EXPECT_EQ(rig->sink.windows()[0].tick, 6000u);
  EXPECT_NEAR(rig->sample().arm[0].tau_Nm, 7.0, 1e-12);
}

TEST(HpulseDevice, RegistersItsKeysWithTheDeviceOwner) {
  auto rig = configured();
  const std::map<std::string, bool> expected_live = {
      {"loop.rate_Hz", false},          {"algo.fs_Hz", false},
      {"algo.window_s", false},         {"algo.omega_max_dps", true},
      {"algo.sigma_min_deg", true},     {"algo.sigma_max_deg", true},
      {"algo.gamma_min_deg", true},     {"algo.gamma_max_deg", true},
      {"algo.gamma_sat_min_deg", true}, {"algo.gamma_sat_max_deg", true},
      {"algo.delta_max_deg", true},     {"algo.v_max", true},
      {"algo.index_max", true},         {"algo.level_min", false},
      {"algo.level_max", false},        {"spindle.range_mm", false},
      {"spindle.mm_per_level", false},  {"spindle.home_settle_s", false}, {"spring.peak_torque_min_Nm", true},
      {"spring.peak_torque_max_Nm", true}, {"spring.box_weight_torque_Nm", true},
  };
  std::map<std::string, bool> live;
  for (const ParamBinding& binding : rig->params.bindings()) {
    EXPECT_EQ(binding.owner, kDeviceOwner) << binding.key;
    live[binding.key] = binding.live;
  }
  EXPECT_EQ(live, expected_live);
}

TEST(HpulseDevice, ConfigureRefusesABadProfileNamingTheKey) {
  const struct {
    const char* key;
    double value;
    const char* message_part;
  } cases[] = {
      {"algo.fs_Hz", 300, "algo.fs_Hz: loop.rate_Hz / algo.fs_Hz must be a whole number of ticks (1000 / 300"},
      {"spindle.mm_per_level", 5, "spindle.mm_per_level: spindle.range_mm / spindle.mm_per_level must be a whole"},
      {"algo.level_max", 5, "algo.level_max: levels 0..5 need 5 spindle steps"},
      {"spindle.mm_per_level", 3, "algo.level_max: levels 0..6 need 6 spindle steps, but spindle.range_mm / "
                                  "spindle.mm_per_level = 4"},
      {"spring.peak_torque_max_Nm", 4, "spring.peak_torque_max_Nm: must not be below spring.peak_torque_min_Nm"},
      {"spring.box_weight_torque_Nm", 4.5, "spring.box_weight_torque_Nm: must lie in [0, spring.peak_torque_min_Nm)"},
      {"algo.sigma_min_deg", 60, "algo.sigma_min_deg: must be below algo.sigma_max_deg"},
      {"algo.gamma_sat_max_deg", 110, "algo.gamma_sat_max_deg:"},
      {"algo.window_s", 6.005, "algo.window_s:"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(std::string(c.key) + " = " + std::to_string(c.value));
    Profile profile = shipped_hpulse_profile();
    ASSERT_TRUE(profile.set(c.key, c.value).ok());
    HpulseDevice device;
    ParamTable params;
    const Status status = device.configure(profile, &params);
    ASSERT_FALSE(status.ok());
    EXPECT_EQ(status.message().rfind(profile.source + ": ", 0), 0u) << status.message();
    EXPECT_NE(status.message().find(c.message_part), std::string::npos) << status.message();
    EXPECT_TRUE(params.bindings().empty());
    EXPECT_EQ(HpulseDevice::check_profile(profile).message(), status.message());
  }
}

TEST(HpulseDevice, ConfigureRefusesABadSpringShapeTable) {
  const struct {
    const char* name;
    void (*spoil)(ProfileTable*);
    const char* message_part;
  } cases[] = {
      {"x unit", [](ProfileTable* t) { t->x_unit = "rad"; }, "tables.spring.shape.x_unit: expected \"deg\", got \"rad\""},
      {"y unit", [](ProfileTable* t) { t->y_unit = "N·m"; }, "tables.spring.shape.y_unit: expected \"1\""},
      {"y above 1", [](ProfileTable* t) { t->y[6] = 1.2; }, "tables.spring.shape.y[6]: 1.2 is outside [0, 1]"},
      {"y negative", [](ProfileTable* t) { t->y[1] = -0.1; }, "tables.spring.shape.y[1]: -0.1 is outside [0, 1]"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    Profile profile = shipped_hpulse_profile();
    c.spoil(&profile.tables.at("spring.shape"));
    const Status status = HpulseDevice::check_profile(profile);
    ASSERT_FALSE(status.ok());
    EXPECT_NE(status.message().find(c.message_part), std::string::npos) << status.message();
  }
  Profile profile = shipped_hpulse_profile();
  profile.tables.erase("spring.shape");
  EXPECT_NE(HpulseDevice::check_profile(profile).message().find("tables.spring.shape: missing"), std::string::npos);
}

TEST(HpulseDevice, ConfigureRefusesAnotherDevicesProfileAndAWrongUnit) {
  Profile flexos = shipped_hpulse_profile();
  flexos.device = "flexos";
  EXPECT_NE(HpulseDevice::check_profile(flexos).message().find("device: expected \"hpulse\", got \"flexos\""),
            std::string::npos);
  Profile wrong_unit = shipped_hpulse_profile();
  wrong_unit.params.at("algo.window_s").unit = "ms";
  EXPECT_NE(HpulseDevice::check_profile(wrong_unit).message().find("params.algo.window_s.unit: expected \"s\""),
            std::string::npos);
}

TEST(HpulseDevice, FailedReconfigureLeavesTheDeviceAsItWas) {
  auto rig = configured();
  Profile bad = shipped_hpulse_profile();
  ASSERT_TRUE(bad.set("algo.fs_Hz", 300).ok());
  ParamTable other;
  EXPECT_FALSE(rig->device.configure(bad, &other).ok());
  EXPECT_EQ(rig->device.config().algo.fs_Hz, 100.0);
  EXPECT_EQ(rig->device.config().decimation(), 10);
}

TEST(HpulseDevice, CheckProfileAcceptsTheShippedProfile) {
  const Status status = HpulseDevice::check_profile(shipped_hpulse_profile());
  EXPECT_TRUE(status.ok()) << status.message();
}

}  // namespace
}  // namespace exo

namespace exo {
namespace {

LoopCommand enable_command(bool on) {
  LoopCommand c;
  c.kind = CommandKind::kEnable;
  c.flag = on;
  return c;
}

LoopCommand home_command() {
  LoopCommand c;
  c.kind = CommandKind::kHome;
  return c;
}

SensorFrame at_home_switch(double spindle_mm) {
  SensorFrame f = frame(90.0, 90.0, spindle_mm);
  for (ArmSensors& arm : f.arm) arm.home_switch = true;
  return f;
}

TEST(HpulseDevice, ADisabledDeviceKeepsItsSpindlesIdleInFixedMode) {
  auto rig = configured();
  rig->device.apply(enable_command(false));
  rig->device.apply(set_mode(Mode::kFixed));
  rig->device.apply(set_level(4));
  const ActuatorCommand command = rig->run(10, frame(90.0, 90.0, 1.0));
  for (const ArmActuation& arm : command.arm) EXPECT_FALSE(arm.spindle_enabled);
  EXPECT_FALSE(rig->device.enabled());
  rig->device.apply(enable_command(true));
  const ActuatorCommand enabled = rig->run(1, frame(90.0, 90.0, 1.0));
  for (const ArmActuation& arm : enabled.arm) {
    EXPECT_TRUE(arm.spindle_enabled);
    EXPECT_DOUBLE_EQ(arm.spindle_target_mm, 8.0);
  }
}

TEST(HpulseDevice, HomeDrivesBothSpindlesOntoTheirHomeSwitchAndZeroesTheEncoderThere) {
  auto rig = configured();
  rig->device.apply(enable_command(false));
  rig->device.apply(home_command());
  EXPECT_TRUE(rig->device.homing());
  const ActuatorCommand seeking = rig->run(5, frame(90.0, 90.0, 3.0));
  for (const ArmActuation& arm : seeking.arm) {
    EXPECT_TRUE(arm.spindle_enabled);
    EXPECT_LT(arm.spindle_target_mm, 3.0 - 12.0 + 1e-9);  // past the home end
  }
  // The encoder reads 1.5 mm where the spindle comes to rest on the switch: once it
  // has been still for spindle.home_settle_s (50 ticks), the drive is told to make it 0.
  const ActuatorCommand settling = rig->run(50, at_home_switch(1.5));
  for (const ArmActuation& arm : settling.arm) EXPECT_FALSE(arm.spindle_set_zero);
  EXPECT_TRUE(rig->device.homing());
  const ActuatorCommand zeroing = rig->run(1, at_home_switch(1.5));
  for (const ArmActuation& arm : zeroing.arm) {
    EXPECT_TRUE(arm.spindle_set_zero);
    EXPECT_FALSE(arm.spindle_enabled);
  }
  EXPECT_FALSE(rig->device.homing());
  for (Arm arm : kArms) EXPECT_FALSE(rig->device.homing_required(arm));
  rig->device.apply(enable_command(true));
  rig->device.apply(set_mode(Mode::kFixed));
  rig->device.apply(set_level(2));
  const ActuatorCommand fixed = rig->run(1, frame(90.0, 90.0, 0.0));
  for (const ArmActuation& arm : fixed.arm) {
    EXPECT_DOUBLE_EQ(arm.spindle_target_mm, 4.0);
    EXPECT_FALSE(arm.spindle_set_zero);
  }
}

TEST(HpulseDevice, ALostSpindleSensorMakesTheLevelUnknownAndHoldsTheSpindleUntilHomed) {
  auto rig = configured();
  rig->device.apply(set_mode(Mode::kFixed));
  rig->device.apply(set_level(3));
  SensorFrame lost = frame(90.0, 90.0, 2.0);
  lost.arm[0].spindle_sensor_ok = false;
  const ActuatorCommand command = rig->run(1, lost);
  EXPECT_FALSE(command.arm[0].spindle_enabled);
  EXPECT_TRUE(command.arm[1].spindle_enabled);
  EXPECT_TRUE(rig->device.homing_required(Arm::kLeft));
  EXPECT_FALSE(rig->device.homing_required(Arm::kRight));
  // The sensor is back, but the position stays unknown until `home`.
  const ActuatorCommand back = rig->run(10, frame(90.0, 90.0, 2.0));
  EXPECT_FALSE(back.arm[0].spindle_enabled);
  EXPECT_EQ(rig->sample().arm[0].level, -1);
  EXPECT_GE(rig->sample().arm[1].level, 0);
}

TEST(HpulseDevice, PositionLostFromTheSupervisorRequiresHomingAndHomeIsRefusedWhileEnabled) {
  auto rig = configured();
  rig->device.position_lost(Arm::kRight);
  EXPECT_TRUE(rig->device.homing_required(Arm::kRight));
  rig->device.apply(home_command());  // enabled: ignored
  EXPECT_FALSE(rig->device.homing());
  rig->device.apply(enable_command(false));
  rig->device.apply(home_command());
  EXPECT_TRUE(rig->device.homing());
  rig->device.apply(enable_command(true));  // no enabling while homing
  EXPECT_FALSE(rig->device.enabled());
  rig->run(51, at_home_switch(0.0));
  EXPECT_FALSE(rig->device.homing_required(Arm::kRight));
}

TEST(HpulseDevice, ADisableEndsAHomingRunAndTheArmStaysRequired) {
  auto rig = configured();
  rig->device.position_lost(Arm::kLeft);
  rig->device.apply(enable_command(false));
  rig->device.apply(home_command());
  rig->run(5, frame(90.0, 90.0, 3.0));
  EXPECT_TRUE(rig->device.homing());
  rig->device.apply(enable_command(false));  // e.g. a fault latched meanwhile
  EXPECT_FALSE(rig->device.homing());
  EXPECT_TRUE(rig->device.homing_required(Arm::kLeft));
  const ActuatorCommand after = rig->run(60, at_home_switch(3.0));
  for (const ArmActuation& arm : after.arm) {
    EXPECT_FALSE(arm.spindle_enabled);
    EXPECT_FALSE(arm.spindle_set_zero);
  }
  EXPECT_TRUE(rig->device.homing_required(Arm::kLeft));
}

}  // namespace
}  // namespace exo
