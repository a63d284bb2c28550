#pragma once
/// \file
/// Figure 4: the real ControlLoop on its simulated clock (`exoctl --fast`), supervised,
/// with the TelemetryWriter running as in exoctl, telemetry off or one full-rate
/// sample stream (every tick, the device's default fields) to a file; and, for the
/// breakdown, the same loop around a device and a backend that do nothing.
#include <cstdint>
#include <string>

#include "scripts/bench/hpulse_rig.hpp"
#include "scripts/bench/thread_clock.hpp"
#include "src/config/profile.hpp"

namespace exo::bench {

struct LoopRun {
  double seconds = 0;            ///< from raising the horizon to the writer's stop
  SchedTimes loop_thread;        ///< the loop thread over the timed part
  SchedTimes writer_thread;      ///< the writer thread over the timed part (until its stop)
  uint64_t records_written = 0;  ///< lines the file stream wrote (0 with telemetry off)
  uint64_t file_bytes = 0;       ///< size of the telemetry file
  uint64_t dropped = 0;          ///< records the loop dropped (0 expected: fast mode waits)
  std::string error;             ///< why the run failed ("" when it worked)
};

/// The device the profile names and its simulator (make_configured_rig) running the
/// scenario (scenario_commands: on Flexos the IMU calibration first). Runs a warm-up
/// of two ring capacities of ticks untimed (with telemetry: until the writer has
/// written it), checks that the device is then assisting (the supervisor enabled, the
/// adaptive mode; on Flexos both motors on; else an error), then times `ticks` ticks
/// up to the writer's stop (it drains the ring and flushes). `telemetry_path` empty:
/// no stream; otherwise a file stream there (removed afterwards).
LoopRun time_fast_loop(const Profile& profile, const Scenario& scenario, uint64_t ticks,
                       const std::string& telemetry_path);

/// The same loop, options and timing around a device and a backend whose calls do
/// nothing, telemetry off: the loop's own cost per tick.
LoopRun time_empty_loop(const Profile& profile, uint64_t ticks);

}  // namespace exo::bench
