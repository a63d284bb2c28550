#include "runtime/rt_setup.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>

#include <cerrno>
#include <cstring>

#include "runtime/sanitizer.hpp"

namespace exo {
namespace {

std::string refused(const char* what, int error) {
  return std::string(what) + " refused: " + std::strerror(error);
}

void set_timer_slack(RtGrant* grant) {
  if (prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL) == 0) {
    grant->timer_slack_1ns = true;
  } else {
    grant->slack_reason = refused("timer slack 1 ns", errno);
  }
}

void set_fifo(int priority, RtGrant* grant) {
  const int lowest = sched_get_priority_min(SCHED_FIFO);
  const int highest = sched_get_priority_max(SCHED_FIFO);
  if (priority < lowest || priority > highest) {
    grant->fifo_reason = "SCHED_FIFO refused: priority " + std::to_string(priority) +
                         " outside " + std::to_string(lowest) + ".." + std::to_string(highest);
    return;
  }
  sched_param param{};
  param.sched_priority = priority;
  const int error = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  if (error != 0) {
    grant->fifo_reason = refused("SCHED_FIFO", error);
    return;
  }
  grant->sched_fifo = true;
  grant->fifo_priority = priority;
}

void lock_memory(RtGrant* grant) {
  if constexpr (kAddressSanitizer || kThreadSanitizer) {
    grant->mlock_reason = "mlockall unavailable under a sanitizer";
  } else if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    grant->mlockall = true;
  } else {
    grant->mlock_reason = refused("mlockall", errno);
  }
}

void append(std::string* text, const std::string& part) {
  if (part.empty()) {
    return;
  }
  if (!text->empty()) {
    *text += "; ";
  }
  *text += part;
}

std::string with_reason(std::string text, const std::string& reason) {
  return reason.empty() ? text : text + " (" + reason + ")";
}

void pin_to_cpu(int cpu, RtGrant* grant) {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (cpu >= CPU_SETSIZE) {
    grant->cpu_reason = "pinning to CPU " + std::to_string(cpu) + " refused: no such CPU";
    return;
  }
  CPU_SET(cpu, &set);
  if (sched_setaffinity(0, sizeof set, &set) != 0) {
    grant->cpu_reason = "pinning to CPU " + std::to_string(cpu) + " refused: " + std::strerror(errno);
    return;
  }
  grant->cpu = cpu;
}

}  // namespace

RtGrant setup_realtime_thread(int fifo_priority, bool want_fifo, bool want_mlock, int cpu) {
  RtGrant grant;
  if (cpu >= 0) pin_to_cpu(cpu, &grant);
  set_timer_slack(&grant);
  if (want_fifo) {
    set_fifo(fifo_priority, &grant);
  } else {
    grant.fifo_reason = "SCHED_FIFO not requested";
  }
  if (want_mlock) {
    lock_memory(&grant);
  } else {
    grant.mlock_reason = "mlockall not requested";
  }
  append(&grant.detail, grant.slack_reason);
  append(&grant.detail, grant.fifo_reason);
  append(&grant.detail, grant.mlock_reason);
  append(&grant.detail, grant.cpu_reason);
  return grant;
}

std::string describe(const RtGrant& grant) {
  const std::string policy = grant.sched_fifo
                                 ? "SCHED_FIFO " + std::to_string(grant.fifo_priority)
                                 : with_reason("SCHED_OTHER", grant.fifo_reason);
  const std::string memory =
      grant.mlockall ? "mlockall" : with_reason("no mlockall", grant.mlock_reason);
  const std::string slack = grant.timer_slack_1ns
                                ? "timer slack 1 ns"
                                : with_reason("default timer slack", grant.slack_reason);
  std::string text = policy + ", " + memory + ", " + slack;
  if (grant.cpu >= 0) text += ", on CPU " + std::to_string(grant.cpu);
  if (!grant.cpu_reason.empty()) text += " (" + grant.cpu_reason + ")";
  return text;
}

void name_this_thread(const char* name) noexcept { pthread_setname_np(pthread_self(), name); }

}  // namespace exo
