#include "src/core/wall_clock.hpp"

#include <atomic>
#include <ctime>

namespace exo {
namespace {

constexpr int64_t kNsPerS = 1'000'000'000;

constinit std::atomic<int64_t> g_offset_ns{0};

}  // namespace

int64_t realtime_now_ns() noexcept {
  timespec now{};
  clock_gettime(CLOCK_REALTIME, &now);
  return static_cast<int64_t>(now.tv_sec) * kNsPerS + now.tv_nsec + g_offset_ns.load(std::memory_order_relaxed);
}

int64_t realtime_offset_ns() noexcept { return g_offset_ns.load(std::memory_order_relaxed); }

void step_realtime_ns(int64_t delta_ns) noexcept { g_offset_ns.fetch_add(delta_ns, std::memory_order_relaxed); }

}  // namespace exo
