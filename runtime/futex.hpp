#pragma once
/// \file
/// Sleeping on a 32-bit atomic word (Linux futex): how the console waits for the loop
/// to reach a tick, and how the --fast loop waits for the console to raise its
/// horizon, without polling a processor away from the other threads.
#include <atomic>
#include <cstdint>

namespace exo {

/// Sleeps while `word` holds `expected`, for at most `timeout_ns` (> 0); may return
/// early (a wake-up, a signal, a changed word): the caller re-checks its condition.
/// No locks, no allocation.
void futex_wait(const std::atomic<uint32_t>& word, uint32_t expected, int64_t timeout_ns) noexcept;

/// Wakes every thread sleeping in futex_wait() on `word`. One system call, no locks,
/// no allocation: real-time safe.
void futex_wake_all(const std::atomic<uint32_t>& word) noexcept;

}  // namespace exo
