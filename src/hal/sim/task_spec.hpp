#pragma once
/// \file
/// The numbers of the simulated subject's tasks, as `profiles/tasks.json` gives them
/// (keys `task.NAME.*`, `room.*`, `variability.*`, `trace.*`, `angle.*`, `load.*`).
/// Plain data: task_profile.cpp fills it, the task generators read it.
#include <string>
#include <vector>

namespace exo {

/// How a task's motion is built (the task's name decides it, see task_profile.cpp).
enum class TaskKind {
  kAlternate,  ///< between a lower and an upper posture, dwelling at each (A..F, rom, stand, rest)
  kIsometric,  ///< a hold with slow drift and corrective returns (isometric)
  kDynamic,    ///< the shelf sequence paced by a metronome (dynamic)
  kCarrying,   ///< pickup, carry, release between table and shelves (carrying)
  kBending,    ///< stand still, bend the trunk to the floor and back (bending)
};

/// One task's numbers. Fields a kind does not use stay 0 (their keys are not bound).
struct TaskSpec {
  std::string name;
  TaskKind kind = TaskKind::kAlternate;

  // --- every task ------------------------------------------------------------
  double seconds = 0;            ///< default duration, s
  double load_kg = 0;            ///< default box mass (both hands), kg
  double elbow_deg = 0;          ///< elbow flexion, deg (0 = straight)
  double sway_sd_deg = 0;        ///< postural sway of each arm (Ornstein–Uhlenbeck), sd, deg
  double sway_tau_s = 1;         ///< its time constant, s
  double rep_offset_sd_deg = 0;  ///< per trial: posture offset, sd, deg
  double rep_pace_sd = 0;        ///< per trial: relative scatter of the pace
  double timing_sd = 0;          ///< per movement: relative scatter of each duration
  double random_start = 0;       ///< 1: the trace starts at a random phase of the cycle
  double paced = 0;              ///< 1: a metronome or cue sets the pace (the subject's own pace does not apply)

  // --- postures and movements (alternate, dynamic, carrying, bending) ----------
  double rep_range_sd = 0;     ///< per trial: relative scatter of the movement range
  double endpoint_sd_deg = 0;  ///< per movement: scatter of each end posture, deg
  double low_deg = 0;          ///< alternate: lower posture, deg
  double high_deg = 0;         ///< alternate: upper posture, deg
  double move_s = 0;           ///< duration of one movement, s
  double dwell_low_s = 0;      ///< alternate: pause at the lower posture, s
  double dwell_high_s = 0;     ///< alternate: pause at the upper posture, s
  double rest_deg = 0;         ///< dynamic, carrying: arms at rest; bending: arms hanging (relative to the trunk), deg
  double bpm = 0;              ///< dynamic, carrying: metronome, beats per minute

  // --- isometric ---------------------------------------------------------------
  double target_deg = 0;         ///< the prescribed posture, deg
  double tolerance_deg = 0;      ///< corrective feedback outside target ± this, deg
  double drift_dps = 0;          ///< mean drift rate of the hold (negative: the arms sag), deg/s
  double drift_sd_dps = 0;       ///< scatter of the drift rate of each hold, deg/s
  double reaction_s = 0;         ///< delay from leaving the band to the correction, s
  double correction_s = 0;       ///< duration of a corrective return, s
  double correction_sd_deg = 0;  ///< scatter of the posture a correction returns to, deg

  // --- carrying ----------------------------------------------------------------
  double still_beats = 0;    ///< beats standing still before each phase
  double pick_s = 0;         ///< pause to pick up or release the box, s
  double carry_deg = 0;      ///< shoulder flexion while carrying, deg
  double step_length_m = 0;  ///< length of one step, m
  double step_amp_deg = 0;   ///< step-synchronous oscillation of the arms, amplitude, deg

  // --- bending -----------------------------------------------------------------
  double stand_s = 0;    ///< standing still before each bend, s
  double bend_s = 0;     ///< bending down, s
  double bottom_s = 0;   ///< pause bent down, s
  double rise_s = 0;     ///< standing back up, s
  double trunk_deg = 0;  ///< trunk inclination bent down, deg
};

/// What every task shares.
struct TaskLibraryConfig {
  double rate_Hz = 0;                  ///< sampling rate of the traces, Hz (`trace.rate_Hz`)
  double max_seconds = 0;              ///< longest trace, s (`trace.max_seconds`)
  double angle_min_deg = 0;            ///< angles are clamped to [min, max], deg (`angle.min_deg`)
  double angle_max_deg = 0;            ///< (`angle.max_deg`)
  double max_load_kg = 0;              ///< heaviest box, kg (`load.max_kg`)
  double subject_offset_sd_deg = 0;    ///< per subject: posture offset, sd, deg
  double subject_pace_sd = 0;          ///< per subject: relative scatter of the pace
  double subject_range_sd = 0;         ///< per subject: relative scatter of the range
  double arm_offset_sd_deg = 0;        ///< per trial and arm: left/right difference, sd, deg
  double pace_min = 0, pace_max = 0;   ///< limits of the pace factor
  double factor_min = 0, factor_max = 0;  ///< limits of the range and timing factors
  double shoulder_height_fraction = 0;  ///< shoulder height / stature (`room.shoulder_height_fraction`)
  double start_table_m = 0;   ///< height of the start table, m (`room.start_table_m`)
  double shelf_lower_m = 0;   ///< shelf heights, m (`room.shelf_*_m`)
  double shelf_middle_m = 0;
  double shelf_top_m = 0;
  double path_m = 0;          ///< walking path of the carrying task, m (`room.path_m`)
};

}  // namespace exo
