#include "runtime/futex.hpp"

#include <linux/futex.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

namespace exo {
namespace {

constexpr int64_t kNsPerSecond = 1'000'000'000;

/// The word's address as the kernel sees it. std::atomic<uint32_t> is a plain 32-bit
/// object (static_assert below), so the futex and the atomic operations meet.
uint32_t* address_of(const std::atomic<uint32_t>& word) noexcept {
  return const_cast<uint32_t*>(reinterpret_cast<const volatile uint32_t*>(&word));
}

static_assert(sizeof(std::atomic<uint32_t>) == sizeof(uint32_t) && std::atomic<uint32_t>::is_always_lock_free);

}  // namespace

void futex_wait(const std::atomic<uint32_t>& word, uint32_t expected, int64_t timeout_ns) noexcept {
  const timespec timeout{static_cast<time_t>(timeout_ns / kNsPerSecond), static_cast<long>(timeout_ns % kNsPerSecond)};
  syscall(SYS_futex, address_of(word), FUTEX_WAIT_PRIVATE, expected, &timeout, nullptr, 0);
}

void futex_wake_all(const std::atomic<uint32_t>& word) noexcept {
  syscall(SYS_futex, address_of(word), FUTEX_WAKE_PRIVATE, INT32_MAX, nullptr, nullptr, 0);
}

}  // namespace exo
