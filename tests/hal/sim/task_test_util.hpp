#pragma once
/// \file
/// The shipped task library and small signal statistics for the task tests.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "src/config/profile.hpp"
#include "src/hal/sim/task_library.hpp"
#include "src/model/arm_model_profile.hpp"

namespace exo::test {

/// profiles/tasks.json of the source tree (a failed load fails the test).
inline const TaskLibrary& library() {
  static const TaskLibrary shipped = [] {
    Result<TaskLibrary> loaded = load_task_library(std::string(EXO_SOURCE_DIR) + "/profiles/tasks.json");
    EXPECT_TRUE(loaded.ok()) << loaded.status().message();
    return loaded.ok() ? loaded.value() : TaskLibrary();
  }();
  return shipped;
}

/// The arm model of the shipped Flexos profile (Flexos paper, Table II).
inline ArmModelConfig arm_model() {
  static const ArmModelConfig config = [] {
    const Result<Profile> profile = load_profile(std::string(EXO_SOURCE_DIR) + "/profiles/flexos.json");
    EXPECT_TRUE(profile.ok()) << profile.status().message();
    const Result<ArmModelConfig> arm = arm_model_config_from_profile(profile.value());
    EXPECT_TRUE(arm.ok()) << arm.status().message();
    return arm.value();
  }();
  return config;
}

/// A request for a 75 kg, 1.80 m subject (the Flexos paper's example).
inline TaskRequest request(std::string_view name, double seconds, uint64_t trial_seed, uint64_t subject_seed,
                           double load_kg = -1) {
  TaskRequest r;
  r.name = name;
  r.seconds = seconds;
  r.load_kg = load_kg;
  r.trial_seed = trial_seed;
  r.subject_seed = subject_seed;
  r.anthropometry = {75, 1.8};
  r.arm = arm_model();
  return r;
}

inline double mean(const std::vector<double>& values) {
  double sum = 0;
  for (double v : values) sum += v;
  return values.empty() ? 0 : sum / static_cast<double>(values.size());
}

inline double stddev(const std::vector<double>& values) {
  const double m = mean(values);
  double sum = 0;
  for (double v : values) sum += (v - m) * (v - m);
  return values.empty() ? 0 : std::sqrt(sum / static_cast<double>(values.size()));
}

/// The q-quantile (nearest rank).
inline double percentile(std::vector<double> values, double q) {
  std::sort(values.begin(), values.end());
  const auto at = static_cast<size_t>(std::llround(q * static_cast<double>(values.size() - 1)));
  return values[at];
}

/// Mean period of an oscillating signal, s: crossings of its mean with a hysteresis
/// of ±band_deg/2, two per cycle.
inline double mean_period_s(const std::vector<double>& values, double dt_s, double band_deg) {
  const double m = mean(values);
  int side = 0;
  std::vector<double> crossings_s;
  for (size_t i = 0; i < values.size(); ++i) {
    const double d = values[i] - m;
    const int now = d > band_deg / 2 ? 1 : d < -band_deg / 2 ? -1 : side;
    if (side != 0 && now != side) crossings_s.push_back(static_cast<double>(i) * dt_s);
    side = now;
  }
  if (crossings_s.size() < 3) return NAN;
  return 2 * (crossings_s.back() - crossings_s.front()) / static_cast<double>(crossings_s.size() - 1);
}

/// Times a movement starts: |rate| rising above threshold_dps after being below it
/// for at least 0.3 s.
inline std::vector<double> movement_onsets_s(const std::vector<double>& rate_dps, double dt_s, double threshold_dps) {
  std::vector<double> onsets_s;
  double quiet_s = 1e9;
  for (size_t i = 0; i < rate_dps.size(); ++i) {
    if (std::abs(rate_dps[i]) > threshold_dps) {
      if (quiet_s >= 0.3) onsets_s.push_back(static_cast<double>(i) * dt_s);
      quiet_s = 0;
    } else {
      quiet_s += dt_s;
    }
  }
  return onsets_s;
}

}  // namespace exo::test
