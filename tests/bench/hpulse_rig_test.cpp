#include "scripts/bench/hpulse_rig.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "src/telemetry/ndjson_encoder.hpp"

namespace exo::bench {
namespace {

Profile shipped_profile(const std::string& device) {
  Result<Profile> profile = load_profile(std::string(EXO_SOURCE_DIR) + "/profiles/" + device + ".json");
  EXPECT_TRUE(profile.ok()) << profile.status().message();
  return profile.value();
}

TEST(ScenarioCommands, OnHpulseAreSineEnableAndAdaptiveModeAtTickZero) {
  const Profile profile = shipped_profile("hpulse");
  Scenario scenario;
  scenario.mean_deg = 70;
  scenario.amplitude_deg = 30;
  scenario.period_s = 2;
  const std::vector<LoopCommand> commands = scenario_commands(profile, scenario);
  ASSERT_EQ(commands.size(), 3u);
  EXPECT_EQ(commands[0].kind, CommandKind::kSimSine);
  EXPECT_EQ(commands[0].a, 70);
  EXPECT_EQ(commands[0].b, 30);
  EXPECT_EQ(commands[0].c, 2);
  EXPECT_EQ(commands[1].kind, CommandKind::kEnable);
  EXPECT_TRUE(commands[1].flag);
  EXPECT_EQ(commands[2].kind, CommandKind::kSetMode);
  EXPECT_EQ(commands[2].mode, Mode::kAdaptive);
  for (const LoopCommand& command : commands) EXPECT_EQ(command.apply_tick, 0u);
  EXPECT_EQ(scenario_start_tick(profile), 0u);
}

TEST(ScenarioCommands, OnFlexosCalibrateFirstAndStartTheScenarioAfterTheCalibration) {
  const Profile profile = shipped_profile("flexos");
  const std::vector<LoopCommand> commands = scenario_commands(profile, Scenario{});
  ASSERT_EQ(commands.size(), 4u);
  EXPECT_EQ(commands[0].kind, CommandKind::kCalibrateImu);
  EXPECT_EQ(commands[0].apply_tick, 0u);
  const uint64_t start_tick = scenario_start_tick(profile);
  const double calibration_ticks = profile.value("calibration.seconds") * profile.value("loop.rate_Hz");
  EXPECT_GT(static_cast<double>(start_tick), calibration_ticks);
  EXPECT_EQ(commands[1].kind, CommandKind::kSimSine);
  EXPECT_EQ(commands[2].kind, CommandKind::kEnable);
  EXPECT_EQ(commands[3].kind, CommandKind::kSetMode);
  for (size_t i = 1; i < commands.size(); ++i) EXPECT_EQ(commands[i].apply_tick, start_tick) << i;
}

TEST(DeviceSampleFields, AreTheDefaultFieldsOfEachDevicesStream) {
  EXPECT_EQ(device_sample_fields(shipped_profile("hpulse")), static_cast<uint32_t>(kHpulseSampleFields));
  EXPECT_EQ(device_sample_fields(shipped_profile("flexos")),
            static_cast<uint32_t>(kFlexosSampleFields | kFieldLevelCmd));
}

TEST(FastLoopOptions, AreThoseOfExoctlFastSupervised) {
  const Profile profile = shipped_profile("flexos");
  const LoopOptions options = fast_loop_options(profile);
  EXPECT_EQ(options.rate_Hz, profile.value("loop.rate_Hz"));
  EXPECT_TRUE(options.simulated_clock);
  EXPECT_EQ(options.overrun_policy, OverrunPolicy::kCatchUp);
  EXPECT_FALSE(options.want_fifo);
  EXPECT_FALSE(options.want_mlock);
  EXPECT_TRUE(options.safety.has_value());
}

}  // namespace
}  // namespace exo::bench
