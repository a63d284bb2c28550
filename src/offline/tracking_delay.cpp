#include "src/offline/tracking_delay.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace exo {
namespace {

/// Prefix sums of values and squares: sums over [begin, end) in O(1).
class PrefixSums {
 public:
  explicit PrefixSums(std::span<const double> values) : sum_(values.size() + 1), sq_(values.size() + 1) {
    for (size_t i = 0; i < values.size(); ++i) {
      sum_[i + 1] = sum_[i] + values[i];
      sq_[i + 1] = sq_[i] + values[i] * values[i];
    }
  }
  double sum(size_t begin, size_t end) const { return sum_[end] - sum_[begin]; }
  double sq(size_t begin, size_t end) const { return sq_[end] - sq_[begin]; }

 private:
  std::vector<double> sum_, sq_;
};

/// Population standard deviation of `values` (non-empty).
double std_dev(std::span<const double> values) {
  const PrefixSums sums(values);
  const double n = static_cast<double>(values.size());
  const double mean = sums.sum(0, values.size()) / n;
  return std::sqrt(std::max(0.0, sums.sq(0, values.size()) / n - mean * mean));
}

}  // namespace

std::optional<double> tracking_delay_s(std::span<const double> desired,
                                       std::span<const double> measured, double dt_s,
                                       double max_lag_s, double min_std_dev_Nm) {
  if (!(dt_s > 0) || desired.size() != measured.size() || desired.empty()) return std::nullopt;
  const auto max_lag = static_cast<std::ptrdiff_t>(std::floor(max_lag_s / dt_s + 1e-9));
  const auto n = static_cast<std::ptrdiff_t>(desired.size());
  if (n < 2 * max_lag + 1) return std::nullopt;
  if (std_dev(desired) < min_std_dev_Nm) return std::nullopt;
  const PrefixSums d(desired), m(measured);
  std::vector<double> r(static_cast<size_t>(2 * max_lag + 1));
  for (std::ptrdiff_t lag = -max_lag; lag <= max_lag; ++lag) {
    const auto begin = static_cast<size_t>(lag < 0 ? -lag : 0);
    const auto end = static_cast<size_t>(lag > 0 ? n - lag : n);
    const auto shift = [lag](size_t i) { return static_cast<size_t>(static_cast<std::ptrdiff_t>(i) + lag); };
    const double count = static_cast<double>(end - begin);
    double cross = 0;
    for (size_t i = begin; i < end; ++i) cross += desired[i] * measured[shift(i)];
    const double sum_d = d.sum(begin, end), sum_m = m.sum(shift(begin), shift(end));
    const double cov = cross - sum_d * sum_m / count;
    const double var_d = d.sq(begin, end) - sum_d * sum_d / count;
    const double var_m = m.sq(shift(begin), shift(end)) - sum_m * sum_m / count;
    const double norm = std::sqrt(var_d * var_m);
    r[static_cast<size_t>(lag + max_lag)] = norm > 0 ? cov / norm : 0;
  }
  size_t best = 0;
  for (size_t i = 1; i < r.size(); ++i) {
    if (r[i] > r[best]) best = i;
  }
  double offset = 0;
  if (best > 0 && best + 1 < r.size()) {
    const double curvature = r[best - 1] - 2 * r[best] + r[best + 1];
    if (curvature < 0) offset = 0.5 * (r[best - 1] - r[best + 1]) / curvature;
  }
  return (static_cast<double>(best) - static_cast<double>(max_lag) + offset) * dt_s;
}

}  // namespace exo
