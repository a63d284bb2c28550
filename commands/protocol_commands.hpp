#pragma once
/// \file
/// The console commands of protocol runs (cmd_protocol.cpp): `subject`, `condition`,
/// `trial`, `stand`, `rest`, `prompt` and `run`, and the argument checks the protocol
/// runner applies to every expanded step before anything runs. Not real-time.
#include <string>
#include <vector>

#include <cstdint>
#include <string_view>

#include "commands/tokenizer.hpp"
#include "src/config/profile.hpp"
#include "src/core/status.hpp"

namespace exo {

/// `trial TASK --seconds S [--load-kg KG]`, parsed.
struct TrialArgs {
  std::string task;
  double seconds = 0;   ///< trial duration, s (> 0)
  double load_kg = -1;  ///< load handled, kg; negative: the task's default
};

/// Parses the arguments after `trial`. Errors name the option.
Result<TrialArgs> parse_trial_args(const std::vector<std::string_view>& args);

/// A subject's build drawn by `subject ID` (negative: not drawn).
struct SubjectBuild {
  double height_m = -1;
  double mass_kg = -1;
};

/// The build of subject `id` drawn from `seed` and the id around the profile's
/// population: height from subject.height_mean_m / subject.height_sd_m, then mass from
/// subject.bmi_mean_kg_m2 / subject.bmi_sd_kg_m2 (mass = BMI·height²) or else
/// subject.mass_mean_kg / subject.mass_sd_kg; each draw within 3 standard deviations.
/// Nothing is drawn when the profile lacks subject.height_m and subject.mass_kg or the
/// height keys; the mass is not drawn without either pair of its keys.
SubjectBuild draw_subject_build(const Profile& profile, uint64_t seed, std::string_view id);

/// Checks one console command of an expanded protocol without running it: the
/// arguments of `subject`, `condition`, `trial`, `stand`, `rest` and `wait` (other
/// commands are checked when they run). Returns the session time it takes, s
/// (trial, stand, rest, wait; 0 for the others). Errors are prefixed with the name.
Result<double> check_protocol_step(const Words& words);

}  // namespace exo
