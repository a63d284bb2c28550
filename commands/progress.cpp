#include "commands/progress.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>

#include "commands/context.hpp"
#include "src/core/number_text.hpp"

namespace exo {
namespace {

std::string fixed2(double value) {
  if (!std::isfinite(value)) return "-";
  char text[32];
  std::snprintf(text, sizeof text, "%.2f", value);
  return text;
}

std::string level_text(int level) { return level < 0 ? "-" : std::to_string(level); }

/// The level an arm is at in a sample: reached (H-PULSE) or commanded (Flexos).
int sample_level(const Context& c, const ArmSample& arm) {
  return c.device_name() == "flexos" ? arm.level_cmd : arm.level;
}

}  // namespace

std::string clock_text(double seconds) {
  const long total = seconds > 0 ? std::lround(seconds) : 0;
  char text[32];
  std::snprintf(text, sizeof text, "%02ld:%02ld:%02ld", total / 3600, total / 60 % 60, total % 60);
  return text;
}

std::string trial_summary_line(const TrialSummary& s) {
  const TrialInfo& t = s.trial;
  // Outside a protocol run a trial has no position: "trial subject ...".
  std::string line = t.count > 0 ? "trial " + std::to_string(t.index) + "/" + std::to_string(t.count) : "trial";
  line += " subject " + std::string(t.subject.data()[0] ? t.subject.data() : "-");
  line += " condition " + std::string(t.condition.data()[0] ? t.condition.data() : "-");
  line += " task " + std::string(t.task.data()) + " " + number_text(t.seconds) + " s";
  if (t.load_kg > 0) line += " load " + number_text(t.load_kg) + " kg";
  line += ": effort RMS flexor L/R " + fixed2(s.flexor_rms_Nm[0]) + "/" + fixed2(s.flexor_rms_Nm[1]) +
          " N\u00b7m, level median L/R " + level_text(s.level_median[0]) + "/" + level_text(s.level_median[1]);
  return line;
}

std::array<double, kArmCount> flexor_rms_Nm(const std::array<LoopStatus::EffortTotals, kArmCount>& before,
                                            const std::array<LoopStatus::EffortTotals, kArmCount>& after) {
  std::array<double, kArmCount> rms{};
  for (size_t arm = 0; arm < kArmCount; ++arm) {
    const uint64_t samples = after[arm].samples - before[arm].samples;
    const double sum = after[arm].flexor_sq_sum_Nm2 - before[arm].flexor_sq_sum_Nm2;
    rms[arm] = samples == 0 ? std::nan("") : std::sqrt(std::max(0.0, sum) / static_cast<double>(samples));
  }
  return rms;
}

int median_level(std::vector<int> levels) {
  if (levels.empty()) return -1;
  const auto middle = levels.begin() + static_cast<std::ptrdiff_t>(levels.size() / 2);
  std::nth_element(levels.begin(), middle, levels.end());
  return *middle;
}

Progress::Progress(std::ostream& err, bool terminal, double planned_s, double start_s)
    : err_(err), terminal_(terminal), planned_s_(planned_s), start_s_(start_s) {}

void Progress::step(const Context& c, const std::string& activity) {
  activity_ = activity;
  if (terminal_) draw(c);
}

void Progress::trial_started(const Context& c, const TrialInfo& trial) {
  in_trial_ = true;
  trial_ = trial;
  activity_ = "trial " + std::to_string(trial.index) + "/" + std::to_string(trial.count) + " " +
              trial.subject.data() + " " + trial.condition.data() + " " + trial.task.data();
  effort_at_start_ = c.loop().status().effort;
  for (std::vector<int>& levels : levels_) levels.clear();
  if (terminal_) draw(c);
}

void Progress::trial_ended(const Context& c) {
  if (!in_trial_) return;
  in_trial_ = false;
  TrialSummary summary;
  summary.trial = trial_;
  summary.flexor_rms_Nm = flexor_rms_Nm(effort_at_start_, c.loop().status().effort);
  for (size_t arm = 0; arm < kArmCount; ++arm) summary.level_median[arm] = median_level(levels_[arm]);
  if (terminal_) {
    draw(c);
  } else {
    err_ << trial_summary_line(summary) << "\n" << std::flush;
  }
}

void Progress::during_wait(const Context& c) {
  if (in_trial_) {
    const Sample sample = c.loop().status().sample;
    for (size_t arm = 0; arm < kArmCount; ++arm) levels_[arm].push_back(sample_level(c, sample.arm[arm]));
  }
  if (!terminal_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_draw_ < std::chrono::duration<double>(kRefreshPeriod_s)) return;
  draw(c);
}

void Progress::draw(const Context& c) {
  last_draw_ = std::chrono::steady_clock::now();
  const double elapsed_s = c.session_s() - start_s_;
  err_ << "\r\x1b[K" << activity_ << "  elapsed " << clock_text(elapsed_s) << "  remaining "
       << clock_text(planned_s_ - elapsed_s) << std::flush;
  drawn_ = true;
}

void Progress::finish() {
  if (terminal_ && drawn_) err_ << "\n" << std::flush;
  drawn_ = false;
}

}  // namespace exo
