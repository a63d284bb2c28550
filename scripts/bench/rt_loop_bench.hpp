#pragma once
/// \file
/// The loop's side of figures 1, 2, 3 and 6: the real ControlLoop around the Flexos
/// device and its simulator (make_simulated_rig), configured from the profile and
/// supervised as exoctl runs them, with the TelemetryWriter running, on the real clock
/// (skipping missed periods, SCHED_FIFO, mlockall, pinned to one CPU). The simulated
/// subject swings both arms and the device assists (adaptive mode). Optionally a
/// console thread queues harmless commands (figure 6), and a full-rate NDJSON sample
/// stream goes to a pipe whose reader, on the other CPU, keeps up or stalls (figure 2).
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>

#include "runtime/control_loop.hpp"
#include "runtime/rig_config.hpp"
#include "runtime/telemetry_writer.hpp"
#include "scripts/bench/histogram_percentiles.hpp"
#include "src/config/profile.hpp"

namespace exo::bench {

enum class TelemetryMode {
  kOff,          ///< no stream (the writer runs, as in exoctl)
  kPipe,         ///< every sample to a pipe; the reader keeps up
  kStalledPipe,  ///< the same; the reader stops reading for a stretch, then drains
};

struct RtLoopSpec {
  const Profile* profile = nullptr;  ///< a checked Flexos profile
  uint64_t seed = 1;                 ///< the simulator's seed
  int cpu = 0;                       ///< the loop's CPU
  int reader_cpu = 1;                ///< the pipe's reader's CPU
  int fifo_priority = 80;
  size_t ring_capacity = LoopOptions{}.ring_capacity;  ///< telemetry ring, records
  TelemetryMode telemetry = TelemetryMode::kOff;
  /// kStalledPipe: the reader reads nothing from loop time stall_start_s to stall_end_s, s.
  double stall_start_s = 0;
  double stall_end_s = 0;
  bool command_traffic = false;  ///< a console thread queues harmless commands (figure 6)
  uint64_t command_seed = 0;     ///< the random intervals between them
};

/// What the pipe's reader received, against what the loop and the stream say was lost.
struct PipeAccounting {
  uint64_t lines = 0;             ///< lines received (header, samples, windows, drops, end, ...)
  uint64_t samples = 0;           ///< sample lines
  /// Tick indices 0 .. ticks − 1 with no sample received: the periods the loop
  /// skipped, and the samples lost to a full ring.
  uint64_t ticks_absent = 0;
  uint64_t windows_missing = 0;   ///< window records absent from each arm's k sequence
  uint64_t drops_reported = 0;    ///< sum of the stream's drops records' "dropped"
  uint64_t malformed = 0;         ///< lines that could not be read, or out of order
};

/// One run's figures, read after the loop stopped.
struct RtLoopRun {
  RtGrant grant;                  ///< what the loop thread obtained
  LatencyCounts latency;          ///< its wake-up histogram
  uint64_t ticks = 0;             ///< tick indices passed (run or skipped)
  uint64_t skipped_periods = 0;   ///< status().overruns
  int64_t allocations = 0;        ///< status().loop_allocations (-1: not counted)
  long minor_faults = 0;          ///< status().loop_minor_faults (after the loop's warm-up)
  uint64_t dropped = 0;           ///< the loop's dropped() records
  bool assisting_at_end = false;  ///< the supervisor still enabled when the loop stopped
  uint64_t commands_queued = 0;   ///< harmless commands the console thread queued
  uint64_t commands_refused = 0;  ///< of those, refused by a full queue
  uint64_t command_latency_p50_ticks = 0, command_latency_p999_ticks = 0, command_latency_max_ticks = 0;
  uint64_t commands_applied = 0;  ///< every command the loop applied (setup ones included)
  PipeAccounting pipe;            ///< kPipe, kStalledPipe
  std::string error;              ///< why the run failed ("" when it worked)
};

/// One real-time run: construct, start(), assist(), let it run (run_until(), or while
/// a reference runs beside it), finish(). Not copyable.
class RtLoop {
 public:
  explicit RtLoop(const RtLoopSpec& spec);
  ~RtLoop();
  RtLoop(const RtLoop&) = delete;
  RtLoop& operator=(const RtLoop&) = delete;

  /// Starts the writer, the pipe's reader and the loop (tick 0 at once).
  Status start();
  /// Console side: calibrates the IMUs (the subject still), then starts the subject's
  /// swing, enables the device in adaptive mode, and with command_traffic starts the
  /// command thread. Every command stamped as Context::stamp() does in real time.
  Status assist();
  /// Blocks until the loop has passed `seconds` of ticks since its start.
  void run_until(double seconds);
  /// Stops the command thread, the loop and the writer, lets the reader drain the
  /// pipe, and reads the figures.
  RtLoopRun finish();

 private:
  struct Reader;
  LoopCommand stamped(LoopCommand command) const;
  void send(const LoopCommand& command);
  void command_traffic();
  /// Stops the command thread, the loop and the writer; joins the reader.
  void shutdown();

  RtLoopSpec spec_;
  std::unique_ptr<SimulatedRig> rig_;
  Status configured_;
  double rate_Hz_ = 0;
  std::unique_ptr<ControlLoop> loop_;
  std::unique_ptr<TelemetryWriter> writer_;
  std::unique_ptr<Reader> reader_;
  int pipe_write_fd_ = -1;
  std::thread commands_;
  std::atomic<bool> stop_commands_{false};
  bool feed_forward_ = true;  ///< the device's setting, sent back unchanged
  uint64_t queued_ = 0, refused_ = 0;
  std::string error_;
};

}  // namespace exo::bench
