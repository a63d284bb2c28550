#pragma once
/// \file
/// The per-task and per-condition tables of `report`, built from the per-trial
/// statistics (trial_stats.hpp), and an aligned-column text layout shared by all the
/// report's tables.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "src/core/arm.hpp"
#include "src/offline/trial_stats.hpp"

namespace exo {

/// Fig. 4's table: per task and arm, the quartiles (quantile.hpp, type 7) of the
/// per-trial median levels.
struct LevelRow {
  std::string task;
  Arm arm = Arm::kLeft;
  size_t trials = 0;
  double median = 0, q1 = 0, q3 = 0, iqr = 0;
  std::string source;  ///< "window", "sample" or "mixed": where the trials' levels came from
};

/// Per condition, task and arm: mean effort RMS over the trials and the mean change
/// against the baseline over the paired trials.
struct EffortRow {
  std::string condition, task;
  Arm arm = Arm::kLeft;
  size_t trials = 0;
  double flexor_rms_Nm = 0, extensor_rms_Nm = 0;
  size_t paired = 0;  ///< trials with a flexor change (a baseline of the same subject and task)
  std::optional<double> flexor_change_pct, extensor_change_pct;
  bool baseline = false;  ///< the baseline condition's own row
};

/// Per condition, task and arm: mean assistance share and mean tracking delay over
/// the trials that have them.
struct AssistRow {
  std::string condition, task;
  Arm arm = Arm::kLeft;
  size_t trials = 0;  ///< trials with an assistance share or a delay
  std::optional<double> assist_pct;
  size_t assist_trials = 0;
  std::optional<double> delay_ms;
  size_t delay_trials = 0;
};

/// Tasks in the task library's order (A..F, then the Flexos tasks, stand, rest), other
/// names after them in order of first appearance; conditions in order of first
/// appearance with the baseline first; left before right.
std::vector<LevelRow> level_rows(const std::vector<TrialArmStats>& trials);
std::vector<EffortRow> effort_rows(const std::vector<TrialArmStats>& trials,
                                   const std::optional<std::string>& baseline);
std::vector<AssistRow> assist_rows(const std::vector<TrialArmStats>& trials,
                                   const std::optional<std::string>& baseline);

/// Aligned columns: cells padded to the widest in their column (UTF-8 code points),
/// two spaces apart, columns from `first_number_column` on right-aligned, trailing
/// spaces dropped, '\n' after each line; control characters in cells shown as '?'.
std::string aligned_table(const std::vector<std::vector<std::string>>& lines,
                          size_t first_number_column);

/// `value` with two decimals, or "-" when absent.
std::string two_decimals(std::optional<double> value);

}  // namespace exo
