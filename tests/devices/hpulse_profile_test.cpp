// The shipped profiles/hpulse.json: complete, bound once, faithful to the paper.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "runtime/rig_config.hpp"
#include "src/devices/hpulse/hpulse_device.hpp"
#include "src/hal/sim/sim_hal.hpp"
#include "tests/devices/shipped_profile.hpp"

namespace exo {
namespace {

TEST(HpulseProfile, ShippedProfileBindsEveryKeyExactlyOnceWithNoUnknownKey) {
  const Profile profile = shipped_hpulse_profile();
  EXPECT_EQ(profile.device, "hpulse");
  HpulseDevice device;
  SimHal hal(1);
  ParamTable params;
  ASSERT_TRUE(device.configure(profile, &params).ok());
  ASSERT_TRUE(hal.configure(profile, &params).ok());
  RuntimeParams runtime;  // the runtime's and the console's own keys
  runtime.register_in(profile, &params);
  const Status status = params.bind(profile, /*refuse_unknown=*/true);
  EXPECT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(runtime.command_lead_s, 0.05);
  std::map<std::string, int> count;
  for (const ParamBinding& binding : params.bindings()) ++count[binding.key];
  EXPECT_EQ(count.size(), profile.params.size());
  for (const auto& [key, n] : count) EXPECT_EQ(n, 1) << key;
}

TEST(HpulseProfile, AlgorithmValuesAreThePapers) {
  const Profile profile = shipped_hpulse_profile();
  const std::map<std::string, double> paper = {
      // H-PULSE paper, Sec. III-B and Table I
      {"algo.window_s", 6},          {"algo.omega_max_dps", 360},   {"algo.sigma_min_deg", 10},
      {"algo.sigma_max_deg", 50},    {"algo.gamma_min_deg", 30},    {"algo.gamma_max_deg", 150},
      {"algo.gamma_sat_min_deg", 80}, {"algo.gamma_sat_max_deg", 100}, {"algo.delta_max_deg", 90},
      {"algo.v_max", 1},             {"algo.index_max", 6},         {"algo.level_min", 0},
      {"algo.level_max", 6},
  };
  for (const auto& [key, value] : paper) {
    SCOPED_TRACE(key);
    ASSERT_NE(profile.find(key), nullptr);
    EXPECT_EQ(profile.value(key), value);
  }
}

TEST(HpulseProfile, HardwareValuesAreThePapers) {
  const Profile profile = shipped_hpulse_profile();
  const std::map<std::string, double> paper = {
      // H-PULSE paper, Sec. II
      {"spindle.range_mm", 12},          {"spindle.mm_per_level", 2},
      {"spring.peak_torque_min_Nm", 4.5}, {"spring.peak_torque_max_Nm", 6.0},
      {"spring.box_weight_torque_Nm", 1.0},
  };
  for (const auto& [key, value] : paper) {
    SCOPED_TRACE(key);
    EXPECT_EQ(profile.value(key), value);
  }
  // One level (2 mm) in about 5 s.
  EXPECT_NEAR(profile.value("spindle.mm_per_level") / profile.value("spindle.speed_mm_per_s"), 5.0, 1e-12);
}

TEST(HpulseProfile, EveryParamDocNamesItsSource) {
  const Profile profile = shipped_hpulse_profile();
  for (const auto& [key, param] : profile.params) {
    SCOPED_TRACE(key);
    const bool sourced = param.doc.find("paper") != std::string::npos ||
                         param.doc.find("assumption") != std::string::npos ||
                         param.doc.find("project choice") != std::string::npos;
    EXPECT_TRUE(sourced) << param.doc;
    EXPECT_FALSE(param.unit.empty());
  }
}

TEST(HpulseProfile, ReadmeDocumentsEveryKeyAndTable) {
  std::ifstream file(std::string(EXO_SOURCE_DIR) + "/profiles/README.md");
  ASSERT_TRUE(file.good());
  std::stringstream text;
  text << file.rdbuf();
  const Profile profile = shipped_hpulse_profile();
  for (const auto& [key, param] : profile.params)
    EXPECT_NE(text.str().find("`" + key + "`"), std::string::npos) << key;
  for (const auto& [key, table] : profile.tables)
    EXPECT_NE(text.str().find("`" + key + "`"), std::string::npos) << key;
}

TEST(HpulseProfile, AValueOutsideItsRangeIsRefusedNamingTheKey) {
  Profile profile = shipped_hpulse_profile();
  const Status status = profile.set("algo.window_s", 100);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.message().rfind("algo.window_s: 100 is outside [1, 60] s", 0), 0u) << status.message();
  EXPECT_EQ(profile.value("algo.window_s"), 6);
}

TEST(HpulseProfile, AnInconsistentValueIsRefusedBeforeItReachesTheDevice) {
  Profile profile = shipped_hpulse_profile();
  ASSERT_TRUE(profile.set("algo.gamma_sat_min_deg", 70).ok());  // in range, but w_stat would jump
  const Status status = HpulseDevice::check_profile(profile);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("algo.gamma_sat_max_deg"), std::string::npos) << status.message();
  EXPECT_TRUE(SimHal::check_profile(profile).ok());
}

TEST(HpulseProfile, AnUnknownKeyIsRefusedByTheRuntimesBind) {
  Profile profile = shipped_hpulse_profile();
  profile.params["algo.sigma_mid_deg"] = ProfileParam{20, 0, 180, "deg", "misspelt"};
  EXPECT_TRUE(HpulseDevice::check_profile(profile).ok());  // other components' keys are allowed here
  HpulseDevice device;
  SimHal hal(1);
  ParamTable params;
  ASSERT_TRUE(device.configure(profile, &params).ok());
  ASSERT_TRUE(hal.configure(profile, &params).ok());
  double command_lead_s = 0;
  params.add("loop.command_lead_s", "s", false, &command_lead_s, kRuntimeOwner);
  const Status status = params.bind(profile);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("params.algo.sigma_mid_deg: unknown key"), std::string::npos) << status.message();
}

}  // namespace
}  // namespace exo
