#include "src/hal/sim/subject_sim.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "src/config/profile.hpp"

namespace exo {

void SubjectSim::reset(double angle_deg) noexcept {
  trajectory_ = Trajectory{};
  trajectory_.a = angle_deg;
  blend_s_ = 0;
  blend_from_deg_ = angle_deg;
  blend_from_elbow_deg_ = 0;
  commanded_load_kg_ = 0;
}

void SubjectSim::hold(double t_s, double angle_deg) noexcept {
  Trajectory next;
  next.start_s = t_s;
  next.a = angle_deg;
  start(next);
}

void SubjectSim::sine(double t_s, double mean_deg, double amplitude_deg, double period_s) noexcept {
  Trajectory next;
  next.kind = Kind::kSine;
  next.start_s = t_s;
  next.a = mean_deg;
  next.b = amplitude_deg;
  next.c = period_s;
  start(next);
}

void SubjectSim::trace(double t_s, const Trace& trace, Arm column) noexcept {
  Trajectory next;
  next.kind = Kind::kTrace;
  next.start_s = t_s;
  next.t_s = &trace.t_s;
  const auto i = static_cast<size_t>(index(column));
  next.theta_deg = &trace.theta_deg[i];
  if (trace.elbow_deg[i].size() == trace.t_s.size()) next.elbow_deg = &trace.elbow_deg[i];
  if (trace.load_kg[i].size() == trace.t_s.size()) next.load_kg = &trace.load_kg[i];
  start(next);
}

void SubjectSim::trace_trunk(double t_s, const Trace& trace) noexcept {
  Trajectory next;
  next.kind = Kind::kTrace;
  next.start_s = t_s;
  next.t_s = &trace.t_s;
  next.theta_deg = &trace.trunk_deg;
  start(next);
}

void SubjectSim::start(const Trajectory& next) noexcept {
  blend_from_deg_ = angle_deg(next.start_s);
  blend_from_elbow_deg_ = elbow_deg(next.start_s);
  blend_s_ = transition_s_;
  trajectory_ = next;
}

template <class Sine>
double SubjectSim::trajectory_deg(double t_s, Sine&& sine) const noexcept {
  const double elapsed_s = t_s - trajectory_.start_s;
  switch (trajectory_.kind) {
    case Kind::kHold:
      return trajectory_.a;
    case Kind::kSine:
      if (!(trajectory_.c > 0)) return trajectory_.a;
      return trajectory_.a + trajectory_.b * sine(2.0 * std::numbers::pi * elapsed_s / trajectory_.c);
    case Kind::kTrace:
      return interpolate(*trajectory_.t_s, *trajectory_.theta_deg, trajectory_.t_s->front() + elapsed_s);
  }
  return trajectory_.a;
}

double SubjectSim::trajectory_elbow_deg(double t_s) const noexcept {
  if (trajectory_.elbow_deg == nullptr) return 0.0;
  return interpolate(*trajectory_.t_s, *trajectory_.elbow_deg, trajectory_.t_s->front() + (t_s - trajectory_.start_s));
}

double SubjectSim::blend(double t_s, double from, double to) const noexcept {
  const double elapsed_s = t_s - trajectory_.start_s;
  if (!(elapsed_s < blend_s_)) return to;
  const double u = elapsed_s / blend_s_;
  const double s = u * u * (3.0 - 2.0 * u);
  return from + s * (to - from);
}

double SubjectSim::memo_sin(double phase_rad) noexcept {
  return sine_memo_.at(phase_rad, [](double x) noexcept { return std::sin(x); });
}

double SubjectSim::angle_deg(double t_s) const noexcept {
  return blend(t_s, blend_from_deg_, trajectory_deg(t_s, [](double x) noexcept { return std::sin(x); }));
}

double SubjectSim::sampled_angle_deg(double t_s) noexcept {
  return blend(t_s, blend_from_deg_, trajectory_deg(t_s, [this](double x) noexcept { return memo_sin(x); }));
}

double SubjectSim::elbow_deg(double t_s) const noexcept {
  return blend(t_s, blend_from_elbow_deg_, trajectory_elbow_deg(t_s));
}

double SubjectSim::accel_rad_per_s2(double t_s, double h_s) noexcept {
  if (!(h_s > 0)) return 0.0;
  constexpr double kRadPerDeg = std::numbers::pi / 180.0;
  const double elapsed_s = t_s - trajectory_.start_s;
  const bool blending = elapsed_s < blend_s_;
  if (!blending && trajectory_.kind == Kind::kHold) return 0.0;
  if (!blending && trajectory_.kind == Kind::kSine && trajectory_.c > 0) {
    // sin φ − 2·sin(φ + θ) + sin(φ + 2θ) = (2·cos θ − 2)·sin(φ + θ), θ = 2π·h / period.
    if (h_s != diff_h_s_ || trajectory_.c != diff_period_s_) {
      diff_coef_ = 2.0 * std::cos(2.0 * std::numbers::pi * h_s / trajectory_.c) - 2.0;
      diff_h_s_ = h_s;
      diff_period_s_ = trajectory_.c;
    }
    const double middle = 2.0 * std::numbers::pi * (elapsed_s + h_s) / trajectory_.c;
    return trajectory_.b * diff_coef_ * memo_sin(middle) / (h_s * h_s) * kRadPerDeg;
  }
  const double q0 = angle_deg(t_s), q1 = angle_deg(t_s + h_s), q2 = angle_deg(t_s + 2.0 * h_s);
  return (q0 - 2.0 * q1 + q2) / (h_s * h_s) * kRadPerDeg;
}

double SubjectSim::load_kg(double t_s) const noexcept {
  const std::vector<double>* column = trajectory_.load_kg;
  if (column == nullptr || column->empty()) return commanded_load_kg_;
  const std::vector<double>& times = *trajectory_.t_s;
  const double at_s = times.front() + (t_s - trajectory_.start_s);
  // The last sample at or before at_s (the first before the trace's start).
  const auto after = std::upper_bound(times.begin(), times.end(), at_s);
  const size_t i = after == times.begin() ? 0 : static_cast<size_t>(after - times.begin()) - 1;
  return (*column)[std::min(i, column->size() - 1)];
}

void apply_subject_command(const LoopCommand& command, double t_s,
                           std::array<SubjectSim, kArmCount>* subjects) noexcept {
  for (Arm arm : kArms) {
    if (!command.arms.has(arm)) continue;
    SubjectSim& subject = (*subjects)[static_cast<size_t>(index(arm))];
    switch (command.kind) {
      case CommandKind::kSimHold:
        subject.hold(t_s, command.a);
        break;
      case CommandKind::kSimSine:
        subject.sine(t_s, command.a, command.b, command.c);
        break;
      case CommandKind::kSimLoad:
        subject.set_load(command.a);
        break;
      case CommandKind::kSimTrace: {
        if (command.trace == nullptr || command.trace->size() == 0) break;
        const Arm other = arm == Arm::kLeft ? Arm::kRight : Arm::kLeft;
        if (command.trace->has(arm)) subject.trace(t_s, *command.trace, arm);
        else if (command.trace->has(other)) subject.trace(t_s, *command.trace, other);
        break;
      }
      default:
        break;
    }
  }
}

void apply_trunk_command(const LoopCommand& command, double t_s, SubjectSim* trunk) noexcept {
  if (command.kind == CommandKind::kSimTrunk) {
    trunk->hold(t_s, command.a);
  } else if (command.kind == CommandKind::kSimTrace && command.trace != nullptr && command.trace->size() != 0 &&
             command.trace->trunk_deg.size() == command.trace->size()) {
    trunk->trace_trunk(t_s, *command.trace);
  } else if (command.kind == CommandKind::kSimTrace && trunk->follows_trace()) {
    // A new trace without a trunk column: the trunk keeps its present inclination
    // rather than go on reading the earlier trace, which the console frees once this
    // one is in force.
    trunk->hold(t_s, trunk->angle_deg(t_s));
  }
}

}  // namespace exo
