#pragma once
/// \file
/// Progress of a protocol run on stderr (never stdout, which may carry NDJSON).
/// On a terminal: one line rewritten in place (`\r`, clear to the end of line), e.g.
/// `trial 3/36 S01 EXO-Fixed D  elapsed 00:12:30  remaining 01:02:00`, refreshed at
/// each step and, at most kRefreshPeriod_s of wall time apart, during waits.
/// Otherwise one line per finished trial:
/// `trial 3/36 subject S01 condition EXO-Fixed task D 120 s: effort RMS flexor L/R
/// 1.02/0.98 N·m, level median L/R 4/4`. Elapsed and remaining are session time.
/// Only stderr text depends on the wall clock; nothing the loop records does.
/// Console thread only; not real-time.
#include <array>
#include <chrono>
#include <iosfwd>
#include <string>
#include <vector>

#include "runtime/control_loop.hpp"
#include "src/core/arm.hpp"

namespace exo {

class Context;

/// The numbers of a finished trial's summary line.
struct TrialSummary {
  TrialInfo trial;
  std::array<double, kArmCount> flexor_rms_Nm{};  ///< RMS of the flexor effort (NaN: no samples)
  std::array<int, kArmCount> level_median{};      ///< median level over the trial (-1: none seen)
};

/// `trial 3/36 subject S01 condition EXO-Fixed task D 120 s: effort RMS flexor L/R
/// 1.02/0.98 N·m, level median L/R 4/4` (no newline).
std::string trial_summary_line(const TrialSummary& summary);

/// `HH:MM:SS` of a duration, s (negative as 0).
std::string clock_text(double seconds);

/// Flexor RMS of each arm between two effort snapshots, N·m (NaN when no samples).
std::array<double, kArmCount> flexor_rms_Nm(const std::array<LoopStatus::EffortTotals, kArmCount>& before,
                                            const std::array<LoopStatus::EffortTotals, kArmCount>& after);

/// Median of levels (the upper one of an even count); -1 when empty.
int median_level(std::vector<int> levels);

class Progress {
 public:
  /// Wall time between two in-place refreshes during a wait, s.
  static constexpr double kRefreshPeriod_s = 0.2;

  /// `planned_s`: the run's planned session time (trials, stands, rests, waits);
  /// `start_s`: the session time the run starts at; `terminal`: in-place line.
  Progress(std::ostream& err, bool terminal, double planned_s, double start_s);

  /// A step begins: `activity` is shown on the terminal line (e.g. `stand 10 s`).
  void step(const Context& c, const std::string& activity);
  /// A trial began at the timeline (after its start command was queued).
  void trial_started(const Context& c, const TrialInfo& trial);
  /// The trial's time has passed: prints its summary (not on a terminal).
  void trial_ended(const Context& c);
  /// Called by Context::wait after each slice: samples the level, refreshes the line.
  void during_wait(const Context& c);
  /// Ends the display (a newline after the terminal line).
  void finish();

 private:
  void draw(const Context& c);

  std::ostream& err_;
  bool terminal_;
  double planned_s_;
  double start_s_;
  std::string activity_;
  bool in_trial_ = false;
  bool drawn_ = false;
  TrialInfo trial_;
  std::array<LoopStatus::EffortTotals, kArmCount> effort_at_start_{};
  std::array<std::vector<int>, kArmCount> levels_;
  std::chrono::steady_clock::time_point last_draw_{};
};

}  // namespace exo
