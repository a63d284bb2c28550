#pragma once
/// \file
/// Per-thread scheduler accounting from /proc/self/task/TID/schedstat, to see where a
/// thread's wall time went: running on a CPU, or runnable but waiting for one.
#include <cstdint>
#include <set>
#include <string>

namespace exo::bench {

/// Kernel thread ids of this process now.
std::set<long> thread_ids();

/// A thread's totals so far, ns (zero when the kernel does not provide them).
struct SchedTimes {
  double on_cpu_ns = 0;    ///< time running
  double waiting_ns = 0;   ///< time runnable, waiting on a run queue
};
SchedTimes sched_times(long tid);

/// The one id in `ids` whose thread is named `name` (/proc/self/task/TID/comm), or 0
/// if there is not exactly one.
long thread_named(const std::set<long>& ids, const std::string& name);

/// The one id in `after` that is not in `before` (0 if there is not exactly one).
long new_thread(const std::set<long>& before, const std::set<long>& after);

}  // namespace exo::bench
