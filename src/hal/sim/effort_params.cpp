#include "src/hal/sim/effort_params.hpp"

#include <cstdlib>

#include "src/model/arm_model_profile.hpp"

namespace exo {

void ParamFollower::bind_or_follow(ParamTable* table, const char* key, const char* unit, bool live, double* dest,
                                   int owner) {
  const int index = table->find(key);
  if (index < 0) {
    table->add(key, unit, live, dest, owner);
    return;
  }
  if (count_ >= kCapacity) std::abort();
  links_[count_++] = {table->bindings()[static_cast<size_t>(index)].target, dest};
}

bool ParamFollower::refresh() const noexcept {
  bool changed = false;
  for (size_t i = 0; i < count_; ++i) {
    if (*links_[i].dest == *links_[i].source) continue;
    *links_[i].dest = *links_[i].source;
    changed = true;
  }
  return changed;
}

Result<EffortParams> EffortParams::from_profile(const Profile& profile) {
  EffortParams params;
  Result<ArmModelConfig> arm = arm_model_config_from_profile(profile);
  if (!arm.ok()) return arm.status();
  params.arm = arm.value();
  Result<Anthropometry> subject = anthropometry_from_profile(profile);
  if (!subject.ok()) return subject.status();
  params.subject = subject.value();
  if (Status s = params.subject.validate(); !s) return Status::Error("subject." + s.message()).prefixed(profile.source);
  return params;
}

void EffortParams::bind_or_follow(ParamTable* table, ParamFollower* follower, int owner) {
  constexpr bool kLive = true;
  const struct {
    const char* key;
    const char* unit;
    double* dest;
  } keys[] = {
      {"arm.upper_mass_fraction", "1", &arm.arm_mass_fraction},
      {"arm.forearm_mass_fraction", "1", &arm.forearm_mass_fraction},
      {"arm.hand_mass_fraction", "1", &arm.hand_mass_fraction},
      {"arm.upper_length_fraction", "1", &arm.arm_length_fraction},
      {"arm.forearm_length_fraction", "1", &arm.forearm_length_fraction},
      {"arm.hand_length_fraction", "1", &arm.hand_length_fraction},
      {"arm.upper_com_fraction", "1", &arm.arm_com_fraction},
      {"arm.forearm_com_fraction", "1", &arm.forearm_com_fraction},
      {"arm.hand_com_fraction", "1", &arm.hand_com_fraction},
      {"arm.load_mass_fraction", "1", &arm.load_mass_fraction},
      {"arm.gravity_m_per_s2", "m/s^2", &arm.gravity_m_per_s2},
      {"subject.mass_kg", "kg", &subject.mass_kg},
      {"subject.height_m", "m", &subject.height_m},
  };
  for (const auto& k : keys) follower->bind_or_follow(table, k.key, k.unit, kLive, k.dest, owner);
}

}  // namespace exo
