#include "runtime/rig_config.hpp"

#include <iterator>

#include "src/devices/flexos/flexos_device.hpp"
#include "src/devices/hpulse/hpulse_device.hpp"
#include "src/hal/sim/flexos_sim_hal.hpp"
#include "src/hal/sim/sim_hal.hpp"

namespace exo {
namespace {

struct PopulationKey {
  const char* key;
  const char* unit;
};
constexpr PopulationKey kPopulationKeys[] = {
    {"subject.height_mean_m", "m"},     {"subject.height_sd_m", "m"},
    {"subject.mass_mean_kg", "kg"},     {"subject.mass_sd_kg", "kg"},
    {"subject.bmi_mean_kg_m2", "kg/m^2"}, {"subject.bmi_sd_kg_m2", "kg/m^2"},
};
static_assert(std::size(kPopulationKeys) == std::size(RuntimeParams{}.population));

}  // namespace

void RuntimeParams::register_in(const Profile& profile, ParamTable* params) {
  params->add("loop.command_lead_s", "s", false, &command_lead_s, kRuntimeOwner);
  for (size_t i = 0; i < std::size(kPopulationKeys); ++i)
    if (profile.find(kPopulationKeys[i].key) != nullptr)
      params->add(kPopulationKeys[i].key, kPopulationKeys[i].unit, true, &population[i], kRuntimeOwner);
  safety.device = profile.device == "flexos" ? SafetyDevice::kFlexos : SafetyDevice::kHpulse;
  register_safety_params(&safety, params, kRuntimeOwner);
}

Status configure_rig(const Profile& profile, Device* device, Hal* hal, ParamTable* params, RuntimeParams* runtime) {
  if (Status s = device->configure(profile, params); !s) return s;
  if (Status s = hal->configure(profile, params); !s) return s;
  runtime->register_in(profile, params);
  if (Status s = params->bind(profile); !s) return s;
  Result<SafetyConfig> safety = safety_config_from_profile(profile);
  if (!safety.ok()) return safety.status();
  runtime->safety = safety.value();
  return Status::Ok();
}

std::unique_ptr<SimulatedRig> make_simulated_rig(const std::string& device, uint64_t seed) {
  auto rig = std::make_unique<SimulatedRig>();
  if (device == "flexos") {
    rig->device = std::make_unique<FlexosDevice>();
    rig->hal = std::make_unique<FlexosSimHal>(seed);
  } else {
    rig->device = std::make_unique<HpulseDevice>();
    rig->hal = std::make_unique<SimHal>(seed);
  }
  return rig;
}

}  // namespace exo
