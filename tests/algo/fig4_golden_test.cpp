// Fig. 4 of the H-PULSE paper reproduced from the task library: Session #1's six
// tasks, each 20 times over 10 subjects (two trials per subject), recorded through
// the simulator's angle sensor model and run through the adaptive algorithm offline.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "src/algo/adaptive_algorithm.hpp"
#include "src/config/profile.hpp"
#include "src/core/rng.hpp"
#include "src/hal/sim/angle_sensor_sim.hpp"
#include "tests/algo/paper_config.hpp"
#include "tests/hal/sim/task_test_util.hpp"

namespace {

constexpr int kSubjects = 10;          // Session #1: 10 subjects (Sec. IV-A)
constexpr int kTrialsPerSubject = 2;   // each task 20 times over them (Sec. IV-C)

/// Quantile with linear interpolation between order statistics (q in [0, 1]).
double quantile(std::vector<double> values, double q) {
  std::sort(values.begin(), values.end());
  const double position = q * static_cast<double>(values.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(position));
  const std::size_t above = std::min(below + 1, values.size() - 1);
  return values[below] + (position - static_cast<double>(below)) * (values[above] - values[below]);
}

double median(const std::vector<double>& values) { return quantile(values, 0.5); }

/// The simulator's angle sensor as the shipped H-PULSE profile configures it.
exo::AngleSensorConfig shipped_sensor() {
  const exo::Result<exo::Profile> profile =
      exo::load_profile(std::string(EXO_SOURCE_DIR) + "/profiles/hpulse.json");
  EXPECT_TRUE(profile.ok()) << profile.status().message();
  exo::AngleSensorConfig sensor;
  sensor.noise_deg = profile->value("sensor.angle_noise_deg");
  sensor.resolution_deg = profile->value("sensor.angle_resolution_deg");
  sensor.min_deg = profile->value("subject.angle_min_deg");
  sensor.max_deg = profile->value("subject.angle_max_deg");
  return sensor;
}

/// Runs one recorded arm as the device would (velocity by the real-time central
/// difference) and returns the median of A over its windows, as the paper reports per trial.
double trial_median_A(const exo::AdaptiveConfig& config, const std::vector<double>& theta_deg) {
  exo::CentralDifference differentiate(1 / config.fs_Hz);
  exo::AdaptiveAlgorithm algo(config);
  std::vector<double> A;
  for (double sample_deg : theta_deg) {
    double aligned_deg = 0, rate_dps = 0;
    exo::WindowResult result;
    if (differentiate.push(sample_deg, &aligned_deg, &rate_dps) && algo.push(aligned_deg, rate_dps, &result)) {
      A.push_back(result.A);
    }
  }
  return A.empty() ? std::nan("") : median(A);
}

struct Expectation {
  const char* task;
  int level;  ///< Fig. 4: median output over the 20 repetitions
};

// Fig. 4 and Section V-A: A, B, C -> 0; D -> ~1; E -> ~5; F -> 6, "always identical
// for the right and left arms". Every task is asserted at the paper's level exactly.
TEST(Fig4Golden, MedianLevelPerTaskMatchesThePaperOnBothArms) {
  const exo::AdaptiveConfig config = paper_config();
  ASSERT_TRUE(config.validate().ok());
  const exo::TaskLibrary& library = exo::test::library();
  ASSERT_EQ(library.config().rate_Hz, config.fs_Hz) << "traces are recorded at the algorithm's rate";
  const exo::AngleSensorConfig sensor_config = shipped_sensor();
  const std::vector<Expectation> expectations = {
      {"A", 0}, {"B", 0}, {"C", 0}, {"D", 1}, {"E", 5}, {"F", 6},
  };
  for (const Expectation& expected : expectations) {
    SCOPED_TRACE(expected.task);
    const double seconds = library.find(expected.task)->seconds;
    std::vector<double> per_trial[exo::kArmCount];
    for (int subject = 0; subject < kSubjects; ++subject) {
      for (int trial = 0; trial < kTrialsPerSubject; ++trial) {
        const uint64_t trial_seed = 1000 * static_cast<uint64_t>(expected.task[0]) + 10 * subject + trial;
        const exo::Result<exo::Trace> trace =
            library.synthesize(exo::test::request(expected.task, seconds, trial_seed, 500 + subject));
        ASSERT_TRUE(trace.ok()) << trace.status().message();
        for (exo::Arm arm : exo::kArms) {
          const auto a = static_cast<size_t>(exo::index(arm));
          exo::AngleSensorSim sensor;
          sensor.set_config(sensor_config);
          sensor.reseed(exo::Rng::derive(trial_seed, 100 + a));
          std::vector<double> recorded_deg;
          for (double true_deg : trace->theta_deg[a]) recorded_deg.push_back(sensor.measure(true_deg));
          per_trial[a].push_back(trial_median_A(config, recorded_deg));
        }
      }
    }
    for (exo::Arm arm : exo::kArms) {
      const auto a = static_cast<size_t>(exo::index(arm));
      const double median_A = median(per_trial[a]);
      const int level = exo::quantize_level(config, median_A);
      std::ostringstream line;
      line << std::fixed << std::setprecision(2) << expected.task << " (" << exo::arm_name(arm) << "): median A "
           << median_A << ", IQR [" << quantile(per_trial[a], 0.25) << ", " << quantile(per_trial[a], 0.75)
           << "], level " << level;
      std::cout << "[ Fig. 4   ] " << line.str() << '\n';
      RecordProperty(std::string("task_") + expected.task + "_" + std::string(exo::arm_name(arm)), line.str());
      EXPECT_EQ(level, expected.level) << line.str();
    }
  }
}

}  // namespace
