#pragma once
/// \file
/// Per-trial statistics of a recording, streamed: trials are the stretches between a
/// `trial_start` and its `trial_end` event; for each trial and arm the median level,
/// the RMS of the simulated flexor and extensor effort, the share of the required
/// torque the exoskeleton supplied and (Flexos) the torque tracking delay. Only the
/// open trial's accumulators are kept; the torque series for the delay only when the
/// samples carry a desired torque (Flexos), decimated to kTrackingRate_Hz.
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "src/core/arm.hpp"
#include "src/core/status.hpp"

namespace exo {

/// Highest rate the torque series for the tracking delay are kept at, Hz; faster
/// samples are decimated (project assumption: 5 ms resolution before the parabolic
/// refinement, bounded memory for 1 kHz recordings).
inline constexpr double kTrackingRate_Hz = 200;
/// Below this mean required torque (|mean(τ_exo + effort)|, N·m) over a trial the
/// assistance share is not given: arms down, nothing to assist (project assumption).
inline constexpr double kMinRequiredTorque_Nm = 0.1;

/// What a `trial_start` / `trial_end` event says about its trial.
struct TrialLabel {
  int index = 0;        ///< `trial`: position in the protocol, from 1
  int count = 0;        ///< `trials`: trials in the protocol (0 when absent)
  std::string subject;  ///< pseudonymous subject id
  std::string condition;
  std::string task;
  double load_kg = 0;   ///< load in each hand, kg (0 when absent)
};

/// Where a trial's level came from.
enum class LevelSource { kNone, kWindow, kSample };
/// "window", "sample" or "none".
const char* level_source_name(LevelSource source);

/// One arm's values of one sample; NaN where the sample does not carry the field (or
/// carries null).
struct ArmSampleValues {
  static constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
  double level = kNone;       ///< level the spring reached (−1: unknown, ignored)
  double tau_exo_Nm = kNone;  ///< assistive torque: tau_j_Nm (Flexos) or tau_Nm (H-PULSE)
  double tau_des_Nm = kNone;  ///< Flexos desired joint torque
  double effort_Nm = kNone;   ///< simulated effort, + flexor, − extensor
};

/// The statistics of one trial and arm.
struct TrialArmStats {
  TrialLabel trial;
  Arm arm = Arm::kLeft;
  size_t windows = 0;  ///< window records of this arm within the trial
  size_t samples = 0;  ///< sample records within the trial
  /// Median of the window levels; without windows, of the sample levels (≥ 0).
  std::optional<double> level_median;
  LevelSource level_source = LevelSource::kNone;
  /// √(Σ max(e, 0)² / n) and √(Σ min(e, 0)² / n) over the n samples with an effort, N·m.
  std::optional<double> flexor_rms_Nm, extensor_rms_Nm;
  /// 100·(rms − baseline)/baseline against the baseline trials of the same subject,
  /// task and arm (the mean of their RMS); set by pair_with_baseline().
  std::optional<double> flexor_change_pct, extensor_change_pct;
  bool baseline = false;  ///< this trial is of the baseline condition
  /// 100·Σ τ_exo / Σ (τ_exo + effort) over the samples with both, when
  /// |mean(τ_exo + effort)| ≥ kMinRequiredTorque_Nm.
  std::optional<double> assist_pct;
  /// Lag of tau_j_Nm behind tau_des_Nm (tracking_delay.hpp), ms.
  std::optional<double> delay_ms;
};

/// Streams the trials of one recording. Not real-time.
class TrialCollector {
 public:
  /// A `trial_start`. Error when a trial is open.
  Status start(const TrialLabel& label);
  /// A `trial_end`. Error when no trial is open or it is another trial (index).
  Status end(const TrialLabel& label);
  /// A protocol abort or interrupt: the open trial (if any) is left out, incomplete.
  void abandon();
  /// At the end of the file: an open trial is left out, incomplete.
  void finish() { abandon(); }
  bool open() const { return open_; }

  /// A `worn` event: while the subject does not wear the exoskeleton (a NO EXO
  /// condition of the simulator) its torque is taken as 0 in the assistance share.
  void worn(bool on) { worn_ = on; }
  /// A window record's level (ignored outside a trial).
  void window(Arm arm, double level);
  /// One arm of a sample record at t_s (ignored outside a trial).
  void sample(Arm arm, const ArmSampleValues& values, double t_s);

  /// Closed trials, in file order, left arm before right.
  const std::vector<TrialArmStats>& results() const { return results_; }
  size_t trials() const { return results_.size() / kArmCount; }
  /// Trials started and never ended (aborted, interrupted, cut off).
  size_t incomplete() const { return incomplete_; }

 private:
  struct ArmAccumulator {
    size_t samples = 0;
    std::vector<double> window_levels;
    std::vector<double> sample_levels;  // only while the trial has no window
    double flexor_sq_Nm2 = 0, extensor_sq_Nm2 = 0;
    size_t effort_samples = 0;
    double exo_sum_Nm = 0, required_sum_Nm = 0;
    size_t torque_samples = 0;
    std::vector<double> tau_des_Nm, tau_j_Nm, t_s;  // decimated series (Flexos)
  };
  TrialArmStats close_arm(Arm arm, ArmAccumulator& acc) const;

  bool open_ = false;
  bool worn_ = true;
  TrialLabel label_;
  std::array<ArmAccumulator, kArmCount> arms_;
  std::vector<TrialArmStats> results_;
  size_t incomplete_ = 0;
};

/// Whether `condition` names a condition without the exoskeleton: "NO EXO",
/// "w.o. Exo" and the like (case-insensitive, whole name, /no.?exo|w\.?o\.? ?exo/).
bool is_no_exo_condition(const std::string& condition);

/// The baseline condition: `requested` if not empty (and some trial has it), else the
/// first condition in `results` for which is_no_exo_condition() holds; nullopt when
/// none.
std::optional<std::string> find_baseline(const std::vector<TrialArmStats>& results,
                                         const std::string& requested);

/// Marks the trials of `baseline` and sets every other trial's effort changes against
/// the mean RMS of the baseline trials of the same subject, task and arm; a change is
/// not given when that mean is below kMinBaselineRms_Nm.
void pair_with_baseline(std::vector<TrialArmStats>* results, const std::string& baseline);
/// Smallest baseline RMS a percentage change is taken against, N·m (project assumption).
inline constexpr double kMinBaselineRms_Nm = 0.01;

}  // namespace exo
