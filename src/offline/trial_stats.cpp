#include "src/offline/trial_stats.hpp"

#include <algorithm>
#include <regex>
#include <tuple>

#include "src/offline/quantile.hpp"
#include "src/offline/tracking_delay.hpp"

namespace exo {
namespace {

/// Tolerance on sample times when decimating, s (encoder times are decimal text).
constexpr double kTimeTolerance_s = 1e-9;

std::optional<double> rms(double sum_sq, size_t n) {
  if (n == 0) return std::nullopt;
  return std::sqrt(sum_sq / static_cast<double>(n));
}

std::optional<double> change_pct(const std::optional<double>& value, double baseline) {
  if (!value || baseline < kMinBaselineRms_Nm) return std::nullopt;
  return 100.0 * (*value - baseline) / baseline;
}

}  // namespace

const char* level_source_name(LevelSource source) {
  switch (source) {
    case LevelSource::kWindow:
      return "window";
    case LevelSource::kSample:
      return "sample";
    case LevelSource::kNone:
      break;
  }
  return "none";
}

Status TrialCollector::start(const TrialLabel& label) {
  if (open_) {
    return Status::Error("trial_start of trial " + std::to_string(label.index) + " while trial " +
                         std::to_string(label_.index) + " is open");
  }
  open_ = true;
  label_ = label;
  for (ArmAccumulator& acc : arms_) acc = ArmAccumulator{};
  return Status::Ok();
}

Status TrialCollector::end(const TrialLabel& label) {
  if (!open_) {
    return Status::Error("trial_end of trial " + std::to_string(label.index) +
                         " without its trial_start");
  }
  if (label.index != label_.index) {
    return Status::Error("trial_end of trial " + std::to_string(label.index) + " while trial " +
                         std::to_string(label_.index) + " is open");
  }
  for (Arm arm : kArms) results_.push_back(close_arm(arm, arms_[static_cast<size_t>(index(arm))]));
  open_ = false;
  return Status::Ok();
}

void TrialCollector::abandon() {
  if (!open_) return;
  open_ = false;
  ++incomplete_;
  for (ArmAccumulator& acc : arms_) acc = ArmAccumulator{};
}

void TrialCollector::window(Arm arm, double level) {
  if (!open_) return;
  ArmAccumulator& acc = arms_[static_cast<size_t>(index(arm))];
  acc.window_levels.push_back(level);
  if (!acc.sample_levels.empty()) std::vector<double>().swap(acc.sample_levels);
}

void TrialCollector::sample(Arm arm, const ArmSampleValues& v, double t_s) {
  if (!open_) return;
  ArmAccumulator& acc = arms_[static_cast<size_t>(index(arm))];
  ++acc.samples;
  if (acc.window_levels.empty() && std::isfinite(v.level) && v.level >= 0) {
    acc.sample_levels.push_back(v.level);
  }
  if (std::isfinite(v.effort_Nm)) {
    const double e = v.effort_Nm;
    (e > 0 ? acc.flexor_sq_Nm2 : acc.extensor_sq_Nm2) += e * e;
    ++acc.effort_samples;
    if (std::isfinite(v.tau_exo_Nm)) {
      const double exo_Nm = worn_ ? v.tau_exo_Nm : 0.0;  // not worn: nothing reaches the arm
      acc.exo_sum_Nm += exo_Nm;
      acc.required_sum_Nm += exo_Nm + e;
      ++acc.torque_samples;
    }
  }
  if (std::isfinite(v.tau_des_Nm) && std::isfinite(v.tau_exo_Nm)) {
    if (acc.t_s.empty() || t_s - acc.t_s.back() >= 1.0 / kTrackingRate_Hz - kTimeTolerance_s) {
      acc.t_s.push_back(t_s);
      acc.tau_des_Nm.push_back(v.tau_des_Nm);
      acc.tau_j_Nm.push_back(v.tau_exo_Nm);
    }
  }
}

TrialArmStats TrialCollector::close_arm(Arm arm, ArmAccumulator& acc) const {
  TrialArmStats stats;
  stats.trial = label_;
  stats.arm = arm;
  stats.windows = acc.window_levels.size();
  stats.samples = acc.samples;
  if (!acc.window_levels.empty()) {
    stats.level_median = quartiles(acc.window_levels).median;
    stats.level_source = LevelSource::kWindow;
  } else if (!acc.sample_levels.empty()) {
    stats.level_median = quartiles(acc.sample_levels).median;
    stats.level_source = LevelSource::kSample;
  }
  stats.flexor_rms_Nm = rms(acc.flexor_sq_Nm2, acc.effort_samples);
  stats.extensor_rms_Nm = rms(acc.extensor_sq_Nm2, acc.effort_samples);
  if (acc.torque_samples > 0) {
    const double mean_required_Nm = acc.required_sum_Nm / static_cast<double>(acc.torque_samples);
    if (std::abs(mean_required_Nm) >= kMinRequiredTorque_Nm) {
      stats.assist_pct = 100.0 * acc.exo_sum_Nm / acc.required_sum_Nm;
    }
  }
  if (acc.t_s.size() >= 2) {
    const double dt_s = (acc.t_s.back() - acc.t_s.front()) / static_cast<double>(acc.t_s.size() - 1);
    if (const auto delay_s = tracking_delay_s(acc.tau_des_Nm, acc.tau_j_Nm, dt_s)) {
      stats.delay_ms = *delay_s * 1000.0;
    }
  }
  return stats;
}

bool is_no_exo_condition(const std::string& condition) {
  static const std::regex pattern(R"(\s*(no.?exo|w\.?o\.? ?exo)\s*)",
                                  std::regex::icase | std::regex::ECMAScript);
  return std::regex_match(condition, pattern);
}

std::optional<std::string> find_baseline(const std::vector<TrialArmStats>& results,
                                         const std::string& requested) {
  for (const TrialArmStats& r : results) {
    const std::string& condition = r.trial.condition;
    if (requested.empty() ? is_no_exo_condition(condition) : condition == requested) {
      return condition;
    }
  }
  return std::nullopt;
}

void pair_with_baseline(std::vector<TrialArmStats>* results, const std::string& baseline) {
  using Key = std::tuple<std::string, std::string, int>;  // subject, task, arm
  struct Sum {
    Key key;
    double flexor_Nm = 0, extensor_Nm = 0;
    size_t n = 0;
  };
  std::vector<Sum> sums;
  const auto key_of = [](const TrialArmStats& r) {
    return Key{r.trial.subject, r.trial.task, index(r.arm)};
  };
  for (TrialArmStats& r : *results) {
    r.baseline = r.trial.condition == baseline;
    if (!r.baseline || !r.flexor_rms_Nm) continue;
    const Key key = key_of(r);
    auto found = std::find_if(sums.begin(), sums.end(), [&](const Sum& s) { return s.key == key; });
    if (found == sums.end()) found = sums.insert(sums.end(), Sum{key});
    found->flexor_Nm += *r.flexor_rms_Nm;
    found->extensor_Nm += *r.extensor_rms_Nm;
    ++found->n;
  }
  for (TrialArmStats& r : *results) {
    if (r.baseline) continue;
    const Key key = key_of(r);
    const auto found =
        std::find_if(sums.begin(), sums.end(), [&](const Sum& s) { return s.key == key; });
    if (found == sums.end()) continue;
    const double n = static_cast<double>(found->n);
    r.flexor_change_pct = change_pct(r.flexor_rms_Nm, found->flexor_Nm / n);
    r.extensor_change_pct = change_pct(r.extensor_rms_Nm, found->extensor_Nm / n);
  }
}

}  // namespace exo
