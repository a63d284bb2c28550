#pragma once
/// \file
/// Building blocks of the task library's motions: a cyclic list of postures the
/// subject visits (dwelling at each, then moving to the next along a minimum-jerk
/// profile), the box held or not, a step oscillation while dwelling, per-visit
/// scatter; and Ornstein–Uhlenbeck postural sway. Not real-time.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "src/core/rng.hpp"

namespace exo {

/// Minimum-jerk position profile, 0 -> 1 over s in [0, 1] (clamped outside).
double min_jerk(double s);

/// The box while the subject dwells at a posture.
enum class Grip {
  kFree,   ///< not held
  kHeld,   ///< held the whole dwell
  kPick,   ///< picked up half-way through the dwell
  kPlace,  ///< put down half-way through the dwell
};

/// One posture of a cycle: dwell there, then move to the next posture.
struct Waypoint {
  double angle_deg = 0;     ///< nominal posture, deg
  double dwell_s = 0;       ///< nominal pause, s
  double move_s = 0;        ///< nominal movement to the next posture, s (0: none)
  Grip dwell_grip = Grip::kFree;
  bool move_held = false;   ///< the box is held during the movement
  bool keep_angle = false;  ///< stay at the previous posture as reached (no new scatter)
  double osc_amp_deg = 0;   ///< oscillation while dwelling, amplitude, deg
  double osc_period_s = 0;  ///< its period, s
};

/// A cyclic motion.
struct Pattern {
  std::vector<Waypoint> points;  ///< visited in order, then again from the first
  double centre_deg = 0;         ///< range factors scale postures about it, deg
  bool random_start = false;     ///< start at a random point and phase of the cycle
  bool paced = false;            ///< each dwell + movement keeps its nominal length (a beat)
};

/// The trial's scatter of a pattern.
struct Scatter {
  double offset_deg = 0;       ///< added to every posture, deg
  double range = 1;            ///< postures scaled about the centre by it
  double pace = 1;             ///< durations multiplied by it
  double endpoint_sd_deg = 0;  ///< per visit: posture scatter, deg
  double timing_sd = 0;        ///< per visit: relative duration scatter
  double factor_min = 0.5;     ///< limits of each duration factor
  double factor_max = 1.5;
};

/// The pattern's common path (both arms), and whether the box is held, per sample.
struct Path {
  std::vector<double> angle_deg;
  std::vector<uint8_t> held;
};

/// Plays a pattern for `samples` samples of `dt_s`, drawing the scatter from `rng`.
Path play_pattern(const Pattern& pattern, const Scatter& scatter, Rng& rng, size_t samples, double dt_s);

/// Ornstein–Uhlenbeck sway: stationary standard deviation sd_deg, time constant tau_s.
class Sway {
 public:
  Sway(double sd_deg, double tau_s, double dt_s, Rng& rng);
  /// The next sample, deg.
  double next();

 private:
  Rng& rng_;
  double decay_ = 0;
  double kick_deg_ = 0;
  double value_deg_ = 0;
};

/// Central difference of a uniformly sampled signal (one-sided at the ends), per s.
std::vector<double> central_difference(const std::vector<double>& values, double dt_s);

}  // namespace exo
