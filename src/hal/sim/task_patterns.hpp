#pragma once
/// \file
/// The cyclic patterns of the task library's tasks, built from their numbers (and,
/// for the shelf tasks, the shelf postures of one subject). Not real-time.
#include "src/hal/sim/task_motion.hpp"
#include "src/hal/sim/task_spec.hpp"

namespace exo {

/// Shoulder postures of the room's table and shelves for one subject, deg.
struct ShelfPostures {
  double table_deg = 0;
  double lower_deg = 0;
  double middle_deg = 0;
  double top_deg = 0;
};

/// Lower and upper posture in turn (A..F, rom, stand, rest). The box, if any, is
/// held while moving and rests on the shelf during the pauses.
Pattern alternate_pattern(const TaskSpec& spec);

/// Dynamic task (Flexos paper, Sec. III-C): rest -> middle (pick) -> top (place) ->
/// rest -> top (pick) -> middle (place) -> rest, one transition per beat.
Pattern dynamic_pattern(const TaskSpec& spec, const ShelfPostures& shelves);

/// Carrying-load task (Sec. III-C): for each shelf in turn (middle, top, middle,
/// lower): still beats, pickup at the table, still, carry (step oscillation), still,
/// release on the shelf, back to rest; then the same from the shelf to the table.
Pattern carrying_pattern(const TaskSpec& spec, const TaskLibraryConfig& config, const ShelfPostures& shelves);

/// Bending: the pattern of the trunk inclination (upright 0, then bent down).
Pattern bending_pattern(const TaskSpec& spec);

}  // namespace exo
