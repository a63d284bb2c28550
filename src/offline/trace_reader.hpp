#pragma once
/// \file
/// Reads an angle trace for `replay`: a CSV file or an NDJSON recording.
///
/// CSV: a header row, then one row per sample, cells separated by ','. Columns:
///   t                      time, s, strictly increasing (required)
///   theta_deg              angle of both arms, deg, or
///   theta_left_deg, theta_right_deg   per-arm angles, deg (one or both)
///   theta_dot_dps          velocity of both arms, deg/s (with theta_deg), or
///   theta_dot_left_dps, theta_dot_right_dps   per-arm velocities (with that arm's angle)
/// Any other column is refused, so that a misspelt name cannot be ignored. Numbers are
/// read locale-independently; blank lines are skipped; lines may end with "\r\n".
///
/// NDJSON (a recording of `telemetry start`): "sample" records give `t` and the
/// `left`/`right` objects' `theta_deg` (and `theta_dot_dps` if present), except those
/// the flight recorder added around a fault ("recorder":true, off the recording's
/// rate); "event" records with "event":"mark" give the marks; other records (faults,
/// the other events, ...) and members (`state`, ...) are skipped.
#include <cstddef>
#include <string>

#include "src/core/trace.hpp"
#include "src/offline/tool_error.hpp"

namespace exo {

/// Angles outside [kTraceThetaMin_deg, kTraceThetaMax_deg] are refused as implausible.
inline constexpr double kTraceThetaMin_deg = -180;
inline constexpr double kTraceThetaMax_deg = 360;
/// Longest CSV line, bytes (without the terminator).
inline constexpr size_t kMaxCsvLineBytes = 64 * 1024;

/// A trace, or why there is none.
struct TraceResult {
  Trace trace;
  ToolError error;  ///< kExitDataErr "FILE:LINE: ...", kExitNoInput "FILE: cannot open: ...", ...

  bool ok() const { return !error.failed(); }
};

/// Reads `path`: NDJSON if its first non-blank character is '{', CSV otherwise.
/// Not real-time.
TraceResult read_trace(const std::string& path);

}  // namespace exo
