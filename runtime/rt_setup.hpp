#pragma once
/// \file
/// Real-time setup of the control-loop thread: timer slack, SCHED_FIFO, mlockall.
#include <string>

namespace exo {

/// What setup_realtime_thread() obtained. Each request is best effort: a refusal is
/// reported here, never fatal.
struct RtGrant {
  bool timer_slack_1ns = false;  ///< the thread's timer slack is 1 ns
  bool sched_fifo = false;       ///< the thread runs under SCHED_FIFO
  int fifo_priority = 0;         ///< its SCHED_FIFO priority (0 unless sched_fifo)
  bool mlockall = false;         ///< all present and future pages are locked
  /// Why each thing not granted was not, "; "-separated in the order above (empty
  /// when everything was granted), e.g. "SCHED_FIFO refused: Operation not permitted".
  std::string detail;
  std::string slack_reason;  ///< why timer_slack_1ns is false ("" when it is true)
  std::string fifo_reason;   ///< why sched_fifo is false ("" when it is true)
  std::string mlock_reason;  ///< why mlockall is false ("" when it is true)
  int cpu = -1;              ///< the one CPU the thread is pinned to (-1: not pinned)
  std::string cpu_reason;    ///< why a requested pinning failed ("" otherwise)
};

/// Sets the calling thread's timer slack to 1 ns, and if asked, its policy to
/// SCHED_FIFO at `fifo_priority` and locks the process's memory
/// (mlockall(MCL_CURRENT | MCL_FUTURE), which the sanitizers do not support).
/// With `cpu` >= 0 it also pins the thread to that CPU (sched_setaffinity).
/// Called on the loop thread before its first tick. Not real-time.
RtGrant setup_realtime_thread(int fifo_priority, bool want_fifo, bool want_mlock, int cpu = -1);

/// One line for `status`, e.g. "SCHED_FIFO 80, mlockall, timer slack 1 ns" or
/// "SCHED_OTHER (SCHED_FIFO refused: Operation not permitted), no mlockall
/// (mlockall not requested), timer slack 1 ns". Not real-time.
std::string describe(const RtGrant& grant);

/// The runtime's thread names (as `top -H`, `ps -L` and gdb show them, and as the
/// benchmark finds its threads by): at most 15 characters.
inline constexpr const char* kLoopThreadName = "exo-loop";
inline constexpr const char* kWatchdogThreadName = "exo-watchdog";
inline constexpr const char* kWriterThreadName = "exo-telemetry";

/// Names the calling thread (pthread_setname_np); a failure is ignored. Called at the
/// start of a runtime thread, before the loop's first tick. Not real-time.
void name_this_thread(const char* name) noexcept;

}  // namespace exo
