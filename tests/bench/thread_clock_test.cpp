#include "scripts/bench/thread_clock.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <set>
#include <string>
#include <thread>

#include "runtime/rt_setup.hpp"

namespace exo::bench {
namespace {

TEST(NewThread, IsTheOneIdThatAppeared) {
  struct Case {
    std::string name;
    std::set<long> before, after;
    long found;
  };
  const Case cases[] = {
      {"one new id", {10, 11}, {10, 11, 12}, 12},
      {"one new id, another gone", {10, 11}, {11, 15}, 15},
      {"from nothing", {}, {7}, 7},
      {"no new id", {10, 11}, {10, 11}, 0},
      {"only ids gone", {10, 11}, {10}, 0},
      {"two new ids: none is the one", {10}, {10, 12, 13}, 0},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    EXPECT_EQ(new_thread(c.before, c.after), c.found);
  }
}

TEST(ThreadIds, IncludeTheCallingThread) {
  EXPECT_EQ(thread_ids().count(static_cast<long>(gettid())), 1u);
}

TEST(ThreadNamed, FindsTheOneThreadOfThatNameAndNoOther) {
  std::atomic<long> tid{0};
  std::atomic<bool> done{false};
  std::thread named([&] {
    name_this_thread("bench-named");
    tid.store(static_cast<long>(gettid()));
    while (!done.load()) std::this_thread::yield();
  });
  while (tid.load() == 0) std::this_thread::yield();
  const std::set<long> ids = thread_ids();
  EXPECT_EQ(thread_named(ids, "bench-named"), tid.load());
  EXPECT_EQ(thread_named(ids, "bench-other"), 0);
  EXPECT_EQ(thread_named({}, "bench-named"), 0);
  done.store(true);
  named.join();
}

}  // namespace
}  // namespace exo::bench
