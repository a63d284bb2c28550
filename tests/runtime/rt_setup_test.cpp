#include "runtime/rt_setup.hpp"

#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>

#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "runtime/sanitizer.hpp"

namespace exo {
namespace {

/// Runs `work` on a fresh thread, so scheduling changes die with it.
void on_new_thread(const std::function<void()>& work) {
  std::thread thread(work);
  thread.join();
}

TEST(RtSetup, TimerSlackIsSetAndUnrequestedItemsSayNotRequested) {
  RtGrant grant;
  int slack_ns = -1;
  on_new_thread([&] {
    grant = setup_realtime_thread(80, false, false);
    slack_ns = prctl(PR_GET_TIMERSLACK, 0, 0, 0, 0);
  });
  EXPECT_TRUE(grant.timer_slack_1ns);
  EXPECT_EQ(slack_ns, 1);
  EXPECT_FALSE(grant.sched_fifo);
  EXPECT_EQ(grant.fifo_priority, 0);
  EXPECT_FALSE(grant.mlockall);
  EXPECT_EQ(grant.detail, "SCHED_FIFO not requested; mlockall not requested");
  EXPECT_EQ(describe(grant),
            "SCHED_OTHER (SCHED_FIFO not requested), no mlockall (mlockall not requested), "
            "timer slack 1 ns");
}

TEST(RtSetup, FifoIsEitherGrantedAndInForceOrRefusedWithTheReason) {
  RtGrant grant;
  int policy = -1;
  sched_param param{};
  on_new_thread([&] {
    grant = setup_realtime_thread(10, true, false);
    pthread_getschedparam(pthread_self(), &policy, &param);
  });
  if (grant.sched_fifo) {
    EXPECT_EQ(policy, SCHED_FIFO);
    EXPECT_EQ(param.sched_priority, 10);
    EXPECT_EQ(grant.fifo_priority, 10);
    EXPECT_TRUE(grant.fifo_reason.empty());
    EXPECT_EQ(describe(grant).rfind("SCHED_FIFO 10, ", 0), 0u) << describe(grant);
  } else {
    EXPECT_NE(policy, SCHED_FIFO);
    EXPECT_EQ(grant.fifo_reason.rfind("SCHED_FIFO refused: ", 0), 0u) << grant.fifo_reason;
    EXPECT_EQ(describe(grant).rfind("SCHED_OTHER (SCHED_FIFO refused: ", 0), 0u)
        << describe(grant);
  }
}

TEST(RtSetup, PriorityOutsideTheFifoRangeIsRefusedNamingTheRange) {
  RtGrant grant;
  int policy = -1;
  sched_param param{};
  on_new_thread([&] {
    grant = setup_realtime_thread(1000, true, false);
    pthread_getschedparam(pthread_self(), &policy, &param);
  });
  EXPECT_FALSE(grant.sched_fifo);
  EXPECT_NE(policy, SCHED_FIFO);
  EXPECT_EQ(grant.fifo_reason,
            "SCHED_FIFO refused: priority 1000 outside " +
                std::to_string(sched_get_priority_min(SCHED_FIFO)) + ".." +
                std::to_string(sched_get_priority_max(SCHED_FIFO)));
}

TEST(RtSetup, PinningPutsTheThreadOnTheOneCpuAskedFor) {
  RtGrant grant;
  int cpu_now = -1;
  int allowed = 0;
  on_new_thread([&] {
    grant = setup_realtime_thread(10, false, false, 0);
    cpu_now = sched_getcpu();
    cpu_set_t set;
    CPU_ZERO(&set);
    if (sched_getaffinity(0, sizeof set, &set) == 0) allowed = CPU_COUNT(&set);
  });
  EXPECT_EQ(grant.cpu, 0);
  EXPECT_TRUE(grant.cpu_reason.empty());
  EXPECT_EQ(cpu_now, 0);
  EXPECT_EQ(allowed, 1);
}

TEST(RtSetup, PinningToACpuThatDoesNotExistIsRefusedWithTheReason) {
  RtGrant grant;
  on_new_thread([&] { grant = setup_realtime_thread(10, false, false, CPU_SETSIZE - 1); });
  EXPECT_EQ(grant.cpu, -1);
  EXPECT_EQ(grant.cpu_reason.rfind("pinning to CPU " + std::to_string(CPU_SETSIZE - 1) + " refused: ", 0), 0u)
      << grant.cpu_reason;
  EXPECT_NE(grant.detail.find(grant.cpu_reason), std::string::npos);
}

TEST(RtSetup, MlockallIsEitherGrantedOrRefusedWithTheReason) {
  RtGrant grant;
  on_new_thread([&] { grant = setup_realtime_thread(10, false, true); });
  if (grant.mlockall) {
    munlockall();  // the lock is process-wide: leave the other tests as they were
    EXPECT_FALSE(kAddressSanitizer || kThreadSanitizer);
    EXPECT_TRUE(grant.mlock_reason.empty());
    EXPECT_EQ(grant.detail, "SCHED_FIFO not requested");
  } else if (kAddressSanitizer || kThreadSanitizer) {
    EXPECT_EQ(grant.mlock_reason, "mlockall unavailable under a sanitizer");
  } else {
    EXPECT_EQ(grant.mlock_reason.rfind("mlockall refused: ", 0), 0u) << grant.mlock_reason;
  }
}

TEST(RtSetup, DescribeNamesWhatWasGrantedAndWhyTheRestWasNot) {
  struct Case {
    std::string name;
    RtGrant grant;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {"everything granted",
       {true, true, 80, true, "", "", "", "", -1, ""},
       "SCHED_FIFO 80, mlockall, timer slack 1 ns"},
      {"fifo refused",
       {true, false, 0, true, "SCHED_FIFO refused: Operation not permitted", "",
        "SCHED_FIFO refused: Operation not permitted", "", -1, ""},
       "SCHED_OTHER (SCHED_FIFO refused: Operation not permitted), mlockall, timer slack 1 ns"},
      {"nothing granted",
       {false, false, 0, false, "x; y; z", "timer slack 1 ns refused: Invalid argument",
        "SCHED_FIFO not requested", "mlockall refused: Cannot allocate memory", -1, ""},
       "SCHED_OTHER (SCHED_FIFO not requested), no mlockall (mlockall refused: Cannot "
       "allocate memory), default timer slack (timer slack 1 ns refused: Invalid argument)"},
      {"pinned",
       {true, true, 80, true, "", "", "", "", 1, ""},
       "SCHED_FIFO 80, mlockall, timer slack 1 ns, on CPU 1"},
      {"pinning refused",
       {true, true, 80, true, "", "", "", "", -1, "pinning to CPU 9 refused: Invalid argument"},
       "SCHED_FIFO 80, mlockall, timer slack 1 ns (pinning to CPU 9 refused: Invalid argument)"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    EXPECT_EQ(describe(c.grant), c.expected);
  }
}

}  // namespace
}  // namespace exo
