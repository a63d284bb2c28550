#include "src/hal/sim/task_library.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "src/core/number_text.hpp"
#include "src/core/rng.hpp"
#include "src/hal/sim/task_isometric.hpp"
#include "src/hal/sim/task_motion.hpp"
#include "src/hal/sim/task_patterns.hpp"

namespace exo {
namespace {

// Sub-streams of the trial seed.
constexpr uint64_t kPathStream = 0;
constexpr uint64_t kArmStream = 1;  // + arm index

/// The subject's shared factors and the trial's own, combined.
struct Factors {
  double offset_deg = 0;
  double pace = 1;
  double range = 1;
};

Factors draw_factors(const TaskLibraryConfig& config, const TaskSpec& spec, uint64_t subject_seed, Rng& trial) {
  Rng subject(subject_seed);
  const double subject_offset_deg = config.subject_offset_sd_deg * subject.gaussian();
  const double subject_pace = 1 + config.subject_pace_sd * subject.gaussian();
  const double subject_range = 1 + config.subject_range_sd * subject.gaussian();
  Factors f;
  f.offset_deg = subject_offset_deg + spec.rep_offset_sd_deg * trial.gaussian();
  const double trial_range = 1 + spec.rep_range_sd * trial.gaussian();
  const double trial_pace = 1 + spec.rep_pace_sd * trial.gaussian();
  f.range = std::clamp(subject_range * trial_range, config.factor_min, config.factor_max);
  f.pace = std::clamp((spec.paced != 0 ? 1.0 : subject_pace) * trial_pace, config.pace_min, config.pace_max);
  return f;
}

ShelfPostures shelf_postures(const TaskLibraryConfig& config, const TaskRequest& request) {
  auto posture = [&](double height_m) {
    return shelf_shoulder_deg(config, request.anthropometry, request.arm, height_m);
  };
  return {posture(config.start_table_m), posture(config.shelf_lower_m), posture(config.shelf_middle_m),
          posture(config.shelf_top_m)};
}

Status check_request(const TaskLibraryConfig& config, const TaskSpec* spec, const TaskRequest& request) {
  const std::string what = "task " + std::string(request.name);
  if (spec == nullptr) return Status::Error("unknown task '" + std::string(request.name) + "'");
  if (!std::isfinite(request.seconds) || request.seconds <= 0 || request.seconds > config.max_seconds)
    return Status::Error(what + ": duration " + number_text(request.seconds) + " s is outside (0, " +
                         number_text(config.max_seconds) + "] s");
  if (!std::isfinite(request.load_kg) || request.load_kg > config.max_load_kg)
    return Status::Error(what + ": load " + number_text(request.load_kg) + " kg is outside [0, " +
                         number_text(config.max_load_kg) + "] kg");
  // Checked here rather than by Anthropometry::validate(): this library does not link the model's.
  if (!(std::isfinite(request.anthropometry.mass_kg) && request.anthropometry.mass_kg > 0))
    return Status::Error(what + ": mass_kg must be positive");
  if (!(std::isfinite(request.anthropometry.height_m) && request.anthropometry.height_m > 0))
    return Status::Error(what + ": height_m must be positive");
  if (spec->kind == TaskKind::kDynamic || spec->kind == TaskKind::kCarrying) {
    const double reach = request.arm.arm_length_fraction + request.arm.forearm_length_fraction +
                         request.arm.hand_length_fraction * request.arm.hand_com_fraction;
    if (!(reach > 0)) return Status::Error(what + ": the arm model's length fractions are not set");
  }
  return Status::Ok();
}

}  // namespace

double shelf_shoulder_deg(const TaskLibraryConfig& config, const Anthropometry& anthropometry,
                          const ArmModelConfig& arm, double height_m) {
  const double shoulder_m = config.shoulder_height_fraction * anthropometry.height_m;
  const double reach_m = (arm.arm_length_fraction + arm.forearm_length_fraction +
                          arm.hand_length_fraction * arm.hand_com_fraction) *
                         anthropometry.height_m;
  const double cosine = std::clamp((shoulder_m - height_m) / reach_m, -1.0, 1.0);
  return std::acos(cosine) * 180.0 / std::numbers::pi;
}

std::vector<std::string> TaskLibrary::names() const {
  std::vector<std::string> names;
  for (const TaskSpec& spec : tasks_) names.push_back(spec.name);
  return names;
}

const TaskSpec* TaskLibrary::find(std::string_view name) const {
  for (const TaskSpec& spec : tasks_)
    if (spec.name == name) return &spec;
  return nullptr;
}

Result<Trace> TaskLibrary::synthesize(const TaskRequest& request) const {
  const TaskSpec* spec = find(request.name);
  if (Status s = check_request(config_, spec, request); !s) return s;
  const double load_kg = request.load_kg < 0 ? spec->load_kg : request.load_kg;
  const double dt_s = 1.0 / config_.rate_Hz;
  const auto samples = static_cast<size_t>(std::max(1LL, std::llround(request.seconds * config_.rate_Hz)));

  Rng trial(Rng::derive(request.trial_seed, kPathStream));
  const Factors factors = draw_factors(config_, *spec, request.subject_seed, trial);
  Scatter scatter;
  scatter.offset_deg = factors.offset_deg;
  scatter.range = factors.range;
  scatter.pace = factors.pace;
  scatter.endpoint_sd_deg = spec->endpoint_sd_deg;
  scatter.timing_sd = spec->timing_sd;
  scatter.factor_min = config_.factor_min;
  scatter.factor_max = config_.factor_max;

  Path path;
  std::vector<double> trunk_deg(samples, 0.0);
  switch (spec->kind) {
    case TaskKind::kAlternate:
      path = play_pattern(alternate_pattern(*spec), scatter, trial, samples, dt_s);
      break;
    case TaskKind::kDynamic:
      path = play_pattern(dynamic_pattern(*spec, shelf_postures(config_, request)), scatter, trial, samples, dt_s);
      break;
    case TaskKind::kCarrying:
      path = play_pattern(carrying_pattern(*spec, config_, shelf_postures(config_, request)), scatter, trial,
                          samples, dt_s);
      break;
    case TaskKind::kIsometric:
      path.angle_deg = isometric_path(*spec, factors.offset_deg, factors.pace, trial, samples, dt_s);
      path.held.assign(samples, 1);
      break;
    case TaskKind::kBending: {
      // The pattern is the trunk's; the arms hang vertically, i.e. flexed by the
      // trunk inclination relative to the trunk, plus the subject's posture offset.
      Scatter trunk = scatter;
      trunk.offset_deg = 0;
      path = play_pattern(bending_pattern(*spec), trunk, trial, samples, dt_s);
      trunk_deg = path.angle_deg;
      for (double& angle_deg : path.angle_deg) angle_deg += spec->rest_deg + factors.offset_deg;
      break;
    }
  }

  Trace trace;
  trace.source = "task:" + spec->name;
  trace.t_s.resize(samples);
  for (size_t i = 0; i < samples; ++i) trace.t_s[i] = static_cast<double>(i) * dt_s;
  for (Arm arm : kArms) {
    const auto a = static_cast<size_t>(index(arm));
    Rng arm_rng(Rng::derive(request.trial_seed, kArmStream + a));
    const double arm_offset_deg = config_.arm_offset_sd_deg * arm_rng.gaussian();
    Sway sway(spec->sway_sd_deg, spec->sway_tau_s, dt_s, arm_rng);
    std::vector<double>& theta_deg = trace.theta_deg[a];
    theta_deg.resize(samples);
    for (size_t i = 0; i < samples; ++i)
      theta_deg[i] = std::clamp(path.angle_deg[i] + arm_offset_deg + sway.next(), config_.angle_min_deg,
                                config_.angle_max_deg);
    trace.theta_dot_dps[a] = central_difference(theta_deg, dt_s);
    trace.elbow_deg[a].assign(samples, spec->elbow_deg);
    trace.load_kg[a].resize(samples);
    for (size_t i = 0; i < samples; ++i) trace.load_kg[a][i] = path.held[i] ? 0.5 * load_kg : 0.0;
  }
  trace.trunk_deg = std::move(trunk_deg);
  return trace;
}

}  // namespace exo
