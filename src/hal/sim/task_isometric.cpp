#include "src/hal/sim/task_isometric.hpp"

#include <algorithm>

#include "src/hal/sim/task_motion.hpp"

namespace exo {

std::vector<double> isometric_path(const TaskSpec& spec, double offset_deg, double pace, Rng& rng,
                                   size_t samples, double dt_s) {
  enum class Phase { kHolding, kReacting, kCorrecting };
  const double low_deg = spec.target_deg - spec.tolerance_deg;
  const double high_deg = spec.target_deg + spec.tolerance_deg;
  auto draw_rate = [&] { return spec.drift_dps + spec.drift_sd_dps * rng.gaussian(); };

  std::vector<double> path(samples);
  Phase phase = Phase::kHolding;
  double angle_deg = spec.target_deg + offset_deg;
  double rate_dps = draw_rate();
  double phase_end_s = 0;
  double from_deg = 0, to_deg = 0, correction_s = spec.correction_s * pace;
  for (size_t i = 0; i < samples; ++i) {
    const double t_s = static_cast<double>(i) * dt_s;
    switch (phase) {
      case Phase::kHolding:
        angle_deg += rate_dps * dt_s;
        if (angle_deg < low_deg || angle_deg > high_deg) {
          phase = Phase::kReacting;
          phase_end_s = t_s + spec.reaction_s * pace;
        }
        break;
      case Phase::kReacting:
        angle_deg += rate_dps * dt_s;
        if (t_s >= phase_end_s) {
          phase = Phase::kCorrecting;
          from_deg = angle_deg;
          to_deg = std::clamp(spec.target_deg + spec.correction_sd_deg * rng.gaussian(), low_deg, high_deg);
          phase_end_s = t_s + correction_s;
        }
        break;
      case Phase::kCorrecting: {
        const double s = correction_s > 0 ? 1 - (phase_end_s - t_s) / correction_s : 1.0;
        angle_deg = from_deg + (to_deg - from_deg) * min_jerk(s);
        if (t_s >= phase_end_s) {
          phase = Phase::kHolding;
          rate_dps = draw_rate();
        }
        break;
      }
    }
    path[i] = angle_deg;
  }
  return path;
}

}  // namespace exo
