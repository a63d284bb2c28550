#include "src/hal/sim/task_motion.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace exo {

double min_jerk(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * s * (10 + s * (-15 + 6 * s));
}

namespace {

/// One visit of a waypoint with its scatter drawn.
struct Visit {
  size_t index = 0;
  double angle_deg = 0;
  double dwell_s = 0;
  double move_s = 0;
};

class Player {
 public:
  Player(const Pattern& pattern, const Scatter& scatter, Rng& rng)
      : pattern_(pattern), scatter_(scatter), rng_(rng) {}

  Visit visit(size_t index, double previous_deg) {
    const Waypoint& point = pattern_.points[index];
    Visit v;
    v.index = index;
    v.angle_deg = point.keep_angle ? previous_deg
                                   : pattern_.centre_deg + scatter_.offset_deg +
                                         (point.angle_deg - pattern_.centre_deg) * scatter_.range +
                                         scatter_.endpoint_sd_deg * rng_.gaussian();
    v.dwell_s = duration(point.dwell_s);
    v.move_s = duration(point.move_s);
    if (pattern_.paced) {  // the movement's scatter does not move the beat
      const double beat_s = (point.dwell_s + point.move_s) * scatter_.pace;
      v.move_s = std::min(v.move_s, beat_s);
      v.dwell_s = beat_s - v.move_s;
    }
    return v;
  }

  size_t next(size_t index) const { return (index + 1) % pattern_.points.size(); }

 private:
  double duration(double nominal_s) {
    if (nominal_s <= 0) return 0;
    return nominal_s * scatter_.pace *
           std::clamp(1 + scatter_.timing_sd * rng_.gaussian(), scatter_.factor_min, scatter_.factor_max);
  }

  const Pattern& pattern_;
  const Scatter& scatter_;
  Rng& rng_;
};

bool held_in_dwell(Grip grip, double in_dwell_s, double dwell_s) {
  switch (grip) {
    case Grip::kFree: return false;
    case Grip::kHeld: return true;
    case Grip::kPick: return in_dwell_s >= 0.5 * dwell_s;
    case Grip::kPlace: return in_dwell_s < 0.5 * dwell_s;
  }
  return false;
}

}  // namespace

Path play_pattern(const Pattern& pattern, const Scatter& scatter, Rng& rng, size_t samples, double dt_s) {
  Path path;
  path.angle_deg.resize(samples);
  path.held.resize(samples);
  if (pattern.points.empty() || samples == 0) return path;
  Player player(pattern, scatter, rng);
  const size_t count = pattern.points.size();

  size_t first = 0;
  if (pattern.random_start) first = std::min(count - 1, static_cast<size_t>(rng.uniform() * static_cast<double>(count)));
  Visit from = player.visit(first, pattern.centre_deg);
  Visit to = player.visit(player.next(first), from.angle_deg);
  double cycle_s = 0;
  for (const Waypoint& point : pattern.points) cycle_s += (point.dwell_s + point.move_s) * scatter.pace;
  double segment_start_s = pattern.random_start ? -rng.uniform(0, cycle_s) : 0.0;

  for (size_t i = 0; i < samples; ++i) {
    const double t_s = static_cast<double>(i) * dt_s;
    // A pattern whose every duration is 0 would never advance; its first posture holds.
    while (t_s >= segment_start_s + from.dwell_s + from.move_s && from.dwell_s + from.move_s > 0) {
      segment_start_s += from.dwell_s + from.move_s;
      from = to;
      to = player.visit(player.next(from.index), from.angle_deg);
    }
    const Waypoint& point = pattern.points[from.index];
    const double in_segment_s = t_s - segment_start_s;
    if (in_segment_s < from.dwell_s) {
      double angle_deg = from.angle_deg;
      if (point.osc_amp_deg != 0 && point.osc_period_s > 0)
        angle_deg += point.osc_amp_deg * std::sin(2 * std::numbers::pi * in_segment_s / point.osc_period_s);
      path.angle_deg[i] = angle_deg;
      path.held[i] = held_in_dwell(point.dwell_grip, in_segment_s, from.dwell_s);
    } else {
      const double s = from.move_s > 0 ? (in_segment_s - from.dwell_s) / from.move_s : 1.0;
      path.angle_deg[i] = from.angle_deg + (to.angle_deg - from.angle_deg) * min_jerk(s);
      path.held[i] = point.move_held;
    }
  }
  return path;
}

Sway::Sway(double sd_deg, double tau_s, double dt_s, Rng& rng) : rng_(rng) {
  decay_ = std::exp(-dt_s / tau_s);
  kick_deg_ = sd_deg * std::sqrt(1 - decay_ * decay_);
  value_deg_ = sd_deg * rng_.gaussian();
}

double Sway::next() {
  value_deg_ = decay_ * value_deg_ + kick_deg_ * rng_.gaussian();
  return value_deg_;
}

std::vector<double> central_difference(const std::vector<double>& values, double dt_s) {
  const size_t n = values.size();
  std::vector<double> rate(n, 0.0);
  if (n < 2) return rate;
  rate.front() = (values[1] - values[0]) / dt_s;
  rate.back() = (values[n - 1] - values[n - 2]) / dt_s;
  for (size_t i = 1; i + 1 < n; ++i) rate[i] = (values[i + 1] - values[i - 1]) / (2 * dt_s);
  return rate;
}

}  // namespace exo
