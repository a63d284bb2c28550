#pragma once
/// \file
/// Simulated subject of one arm: the shoulder elevation angle follows a prescribed
/// trajectory. When the trajectory changes at time t0, the angle blends from where it
/// was at t0 to the new trajectory with a smoothstep s(u) = 3u² − 2u³,
/// u = (t − t0) / transition_s, so the angle never jumps (transition 0: it does).
/// The elbow angle blends the same way. A trace may also give the elbow angle
/// (linearly interpolated; otherwise the elbow is straight, 0 deg) and the load the
/// hand carries (held from one trace sample to the next); while no playing trace has
/// a load column, the load is the last set_load() value (kSimLoad), 0 at first.
#include <array>
#include <vector>

#include "src/core/arm.hpp"
#include "src/core/trace.hpp"
#include "src/devices/device_command.hpp"
#include "src/hal/sim/exact_memo.hpp"

namespace exo {

class SubjectSim {
 public:
  /// Blend time of the next trajectory changes, s (`subject.transition_s`).
  /// Real-time safe.
  void set_transition(double transition_s) noexcept { transition_s_ = transition_s; }
  /// Holds `angle_deg` from time 0, without a blend. Real-time safe.
  void reset(double angle_deg) noexcept;
  /// From t_s on: a constant angle. Real-time safe.
  void hold(double t_s, double angle_deg) noexcept;
  /// From t_s on: mean + amplitude · sin(2π (t − t_s) / period); period_s > 0 (the
  /// console checks; otherwise it holds the mean). Real-time safe.
  void sine(double t_s, double mean_deg, double amplitude_deg, double period_s) noexcept;
  /// From t_s on: the trace's column for `column` (present and not empty) at
  /// trace.t_s.front() + (t − t_s), linearly interpolated, holding the last value at
  /// the end. The trace must outlive its use (the console owns it). Real-time safe.
  /// The trace's elbow and load columns for `column`, when present, drive the elbow
  /// and the load. Real-time safe.
  void trace(double t_s, const Trace& trace, Arm column) noexcept;
  /// From t_s on: the trace's `trunk_deg` column (not empty) as the angle, the
  /// subject's trunk inclination (no elbow or load columns). Real-time safe.
  void trace_trunk(double t_s, const Trace& trace) noexcept;
  /// True while the trajectory is a trace (it points into the console's trace).
  /// Real-time safe.
  bool follows_trace() const noexcept { return trajectory_.kind == Kind::kTrace; }
  /// The load carried while no playing trace has a load column, kg. Real-time safe.
  void set_load(double load_kg) noexcept { commanded_load_kg_ = load_kg; }
  /// The angle at t_s ≥ the last change, deg. Real-time safe.
  double angle_deg(double t_s) const noexcept;
  /// angle_deg(t_s), the same value, the sine's through the memo that the closed-form
  /// acceleration fills (the phase at t + h there is usually the phase here h
  /// later). Real-time safe.
  double sampled_angle_deg(double t_s) noexcept;
  /// The angle's acceleration at t_s ≥ the last change from the forward second
  /// difference (q(t) − 2·q(t + h) + q(t + 2h)) / h², rad/s² (0 when h_s is not
  /// positive). A sine past its blend gets the same difference in closed form
  /// (one sine instead of three, through the memo), a hold past its blend exactly 0.
  /// Real-time safe.
  double accel_rad_per_s2(double t_s, double h_s) noexcept;
  /// The elbow flexion at t_s ≥ the last change, deg. Real-time safe.
  double elbow_deg(double t_s) const noexcept;
  /// The load the hand carries at t_s ≥ the last change, kg. Real-time safe.
  double load_kg(double t_s) const noexcept;

 private:
  enum class Kind { kHold, kSine, kTrace };
  struct Trajectory {
    Kind kind = Kind::kHold;
    double start_s = 0;
    double a = 0, b = 0, c = 0;  ///< hold: a = angle; sine: mean, amplitude, period
    const std::vector<double>* t_s = nullptr;        ///< trace: time column
    const std::vector<double>* theta_deg = nullptr;  ///< trace: angle column
    const std::vector<double>* elbow_deg = nullptr;  ///< trace: elbow column, or none
    const std::vector<double>* load_kg = nullptr;    ///< trace: load column, or none
  };

  void start(const Trajectory& next) noexcept;
  /// The trajectory's angle at t_s, deg; `sine` is std::sin or the memo's.
  template <class Sine>
  double trajectory_deg(double t_s, Sine&& sine) const noexcept;
  /// std::sin(phase_rad) through sine_memo_.
  double memo_sin(double phase_rad) noexcept;
  double trajectory_elbow_deg(double t_s) const noexcept;
  double blend(double t_s, double from, double to) const noexcept;

  Trajectory trajectory_;
  double transition_s_ = 0;
  double blend_s_ = 0;         ///< blend time of the current change, s
  double blend_from_deg_ = 0;  ///< angle when the current trajectory started, deg
  double blend_from_elbow_deg_ = 0;  ///< elbow angle when it started, deg
  double commanded_load_kg_ = 0;     ///< set_load(), kg
  /// Sine second difference over phase steps θ = 2π·h / period: 2·cos θ − 2, for the
  /// h and period it was computed for.
  double diff_h_s_ = -1, diff_period_s_ = -1, diff_coef_ = 0;
  /// std::sin by its argument (a pure function: never cleared).
  ExactMemo sine_memo_;
};

/// Applies a kSimHold, kSimSine, kSimTrace or kSimLoad command to the subjects of the
/// arms in its mask, starting at `t_s` (a trace drives an arm with its own columns, or
/// with those of the trace's only arm); other kinds are ignored. Real-time safe.
void apply_subject_command(const LoopCommand& command, double t_s,
                           std::array<SubjectSim, kArmCount>* subjects) noexcept;

/// Applies a kSimTrunk command (a = inclination, deg: a hold) or the `trunk_deg`
/// column of a kSimTrace command's trace (when it has one) to the trunk, starting at
/// `t_s`; other commands are ignored. Real-time safe.
void apply_trunk_command(const LoopCommand& command, double t_s, SubjectSim* trunk) noexcept;

}  // namespace exo
