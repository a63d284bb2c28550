#pragma once
/// \file
/// Tracking delay of a torque controller: how long the measured torque lags the
/// desired one, from the lag of their maximum cross-correlation.
#include <optional>
#include <span>

namespace exo {

/// Largest lag searched either way, s (the issue's ±0.5 s).
inline constexpr double kTrackingMaxLag_s = 0.5;
/// The desired torque "varies" when its population standard deviation is at least
/// this, N·m; below it the correlation only sees noise and no delay is given
/// (project assumption).
inline constexpr double kTrackingMinStdDev_Nm = 0.25;

/// Lag, s, of `measured` behind `desired` (both sampled every dt_s > 0, same length):
/// the L in [−max_lag_s, max_lag_s] that maximises the normalised cross-correlation
/// r(L) = Pearson correlation of d[i] and m[i + L] over the N − |L| overlapping
/// samples, refined by a parabola through the peak and its two neighbours when the
/// peak is not at the edge of the range.
/// Positive: the measured torque comes later. nullopt when the desired torque does not
/// vary (standard deviation below min_std_dev_Nm) or the series are shorter than
/// 2·max_lag_s / dt_s + 1 samples. Not real-time.
std::optional<double> tracking_delay_s(std::span<const double> desired,
                                       std::span<const double> measured, double dt_s,
                                       double max_lag_s = kTrackingMaxLag_s,
                                       double min_std_dev_Nm = kTrackingMinStdDev_Nm);

}  // namespace exo
