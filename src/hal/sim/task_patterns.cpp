#include "src/hal/sim/task_patterns.hpp"

#include <algorithm>
#include <cmath>

namespace exo {
namespace {

Waypoint at(double angle_deg, double dwell_s, double move_s, Grip grip, bool move_held) {
  Waypoint point;
  point.angle_deg = angle_deg;
  point.dwell_s = dwell_s;
  point.move_s = move_s;
  point.dwell_grip = grip;
  point.move_held = move_held;
  return point;
}

/// The same posture as the waypoint before, as reached.
Waypoint stay(double angle_deg, double dwell_s, double move_s, Grip grip, bool move_held) {
  Waypoint point = at(angle_deg, dwell_s, move_s, grip, move_held);
  point.keep_angle = true;
  return point;
}

void centre_on_range(Pattern* pattern) {
  const auto [low, high] = std::minmax_element(pattern->points.begin(), pattern->points.end(),
                                               [](const Waypoint& a, const Waypoint& b) { return a.angle_deg < b.angle_deg; });
  pattern->centre_deg = 0.5 * (low->angle_deg + high->angle_deg);
}

}  // namespace

Pattern alternate_pattern(const TaskSpec& spec) {
  Pattern pattern;
  pattern.points = {at(spec.low_deg, spec.dwell_low_s, spec.move_s, Grip::kFree, true),
                    at(spec.high_deg, spec.dwell_high_s, spec.move_s, Grip::kFree, true)};
  pattern.centre_deg = 0.5 * (spec.low_deg + spec.high_deg);
  pattern.random_start = spec.random_start != 0;
  pattern.paced = spec.paced != 0;
  return pattern;
}

Pattern dynamic_pattern(const TaskSpec& spec, const ShelfPostures& shelves) {
  const double beat_s = 60.0 / spec.bpm;
  const double dwell_s = beat_s - spec.move_s;
  Pattern pattern;
  pattern.points = {
      at(spec.rest_deg, dwell_s, spec.move_s, Grip::kFree, false),         // rest, reach the middle shelf
      at(shelves.middle_deg, dwell_s, spec.move_s, Grip::kPick, true),     // grab, lift to the top shelf
      at(shelves.top_deg, dwell_s, spec.move_s, Grip::kPlace, false),      // shelve it, arms back to rest
      at(spec.rest_deg, dwell_s, spec.move_s, Grip::kFree, false),         // rest, reach the top shelf
      at(shelves.top_deg, dwell_s, spec.move_s, Grip::kPick, true),        // grab, lower to the middle shelf
      at(shelves.middle_deg, dwell_s, spec.move_s, Grip::kPlace, false),   // shelve it, arms back to rest
  };
  centre_on_range(&pattern);
  pattern.random_start = spec.random_start != 0;
  pattern.paced = spec.paced != 0;
  return pattern;
}

Pattern carrying_pattern(const TaskSpec& spec, const TaskLibraryConfig& config, const ShelfPostures& shelves) {
  const double beat_s = 60.0 / spec.bpm;
  const double still_s = spec.still_beats * beat_s;
  const double steps = std::max(1.0, std::round(config.path_m / spec.step_length_m));
  Waypoint walk = stay(spec.carry_deg, steps * beat_s, 0, Grip::kHeld, true);
  walk.osc_amp_deg = spec.step_amp_deg;
  walk.osc_period_s = beat_s;
  const double move_s = spec.move_s;
  Pattern pattern;
  // Release on the middle, top, middle and lower shelf in turn (Sec. III-C).
  for (double shelf_deg : {shelves.middle_deg, shelves.top_deg, shelves.middle_deg, shelves.lower_deg}) {
    for (const auto& [pick_deg, place_deg] : {std::pair{shelves.table_deg, shelf_deg}, std::pair{shelf_deg, shelves.table_deg}}) {
      pattern.points.push_back(at(spec.rest_deg, still_s, move_s, Grip::kFree, false));     // still, then reach
      pattern.points.push_back(at(pick_deg, spec.pick_s, move_s, Grip::kPick, true));       // pickup: grab, lift to carry
      pattern.points.push_back(at(spec.carry_deg, still_s, 0, Grip::kHeld, true));          // still before carrying
      pattern.points.push_back(walk);                                                        // carrying, a step per beat
      pattern.points.push_back(stay(spec.carry_deg, still_s, move_s, Grip::kHeld, true));   // still, then reach the shelf
      pattern.points.push_back(at(place_deg, spec.pick_s, move_s, Grip::kPlace, false));    // release, arms back to rest
    }
  }
  centre_on_range(&pattern);
  pattern.random_start = spec.random_start != 0;
  pattern.paced = spec.paced != 0;
  return pattern;
}

Pattern bending_pattern(const TaskSpec& spec) {
  Pattern pattern;
  pattern.points = {at(0, spec.stand_s, spec.bend_s, Grip::kFree, false),
                    at(spec.trunk_deg, spec.bottom_s, spec.rise_s, Grip::kFree, false)};
  pattern.centre_deg = 0;  // the range factor scales the depth of the bend; upright stays 0
  pattern.random_start = spec.random_start != 0;
  pattern.paced = spec.paced != 0;
  return pattern;
}

}  // namespace exo
