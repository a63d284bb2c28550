#pragma once
/// \file
/// Number formatting for the printed figures.
#include <cmath>
#include <cstdio>
#include <string>

namespace exo::bench {

/// `value` with `digits` significant digits, never in exponent form.
inline std::string significant(double value, int digits = 3) {
  if (!std::isfinite(value)) return "n/a";
  int magnitude = value == 0 ? 0 : static_cast<int>(std::floor(std::log10(std::fabs(value))));
  // Rounding to `digits` may carry into the next power of ten (9.996 -> 10.0).
  const double unit = std::pow(10.0, magnitude - digits + 1);
  if (value != 0 && std::fabs(std::round(value / unit) * unit) >= std::pow(10.0, magnitude + 1)) ++magnitude;
  const int decimals = std::max(0, digits - 1 - magnitude);
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  return text;
}

/// The SI prefix (M, k or none) that suits a rate, and its factor (judged on the rate
/// as printed with 3 significant digits, so 999 999 is "1.00 M").
inline double rate_scale(double per_s, std::string* prefix) {
  if (per_s > 0) {
    const double unit = std::pow(10.0, std::floor(std::log10(per_s)) - 2);
    per_s = std::round(per_s / unit) * unit;
  }
  if (per_s >= 1e6) {
    *prefix = "M ";
    return 1e6;
  }
  if (per_s >= 1e3) {
    *prefix = "k ";
    return 1e3;
  }
  *prefix = "";
  return 1;
}

/// A rate with an SI prefix: "2.41 M steps/s".
inline std::string rate_text(double per_s, const std::string& what) {
  std::string prefix;
  const double scale = rate_scale(per_s, &prefix);
  return significant(per_s / scale) + " " + prefix + what + "/s";
}

}  // namespace exo::bench
