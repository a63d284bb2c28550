#pragma once
/// \file
/// The process's view of the calendar clock: CLOCK_REALTIME plus a process-wide
/// offset, which the simulator's `clock_step` fault steps (as an NTP correction or an
/// operator setting the date would). The control loop runs on CLOCK_MONOTONIC and
/// never reads this clock; whatever stamps wall time (file names, session dates) reads
/// realtime_now_ns(), so a step shows there and nowhere else.
#include <cstdint>

namespace exo {

/// CLOCK_REALTIME plus the offset, ns since the Unix epoch. Thread-safe, lock-free.
int64_t realtime_now_ns() noexcept;

/// The offset added to CLOCK_REALTIME now, ns (0 unless a step is in force).
/// Thread-safe, lock-free.
int64_t realtime_offset_ns() noexcept;

/// Adds `delta_ns` to the offset (negative: back). Thread-safe, lock-free.
void step_realtime_ns(int64_t delta_ns) noexcept;

}  // namespace exo
