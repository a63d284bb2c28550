#include "scripts/bench/thread_clock.hpp"

#include <filesystem>
#include <fstream>
#include <string>

namespace exo::bench {

std::set<long> thread_ids() {
  std::set<long> ids;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/proc/self/task", ec)) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") == std::string::npos) ids.insert(std::stol(name));
  }
  return ids;
}

SchedTimes sched_times(long tid) {
  SchedTimes times;
  std::ifstream file("/proc/self/task/" + std::to_string(tid) + "/schedstat");
  file >> times.on_cpu_ns >> times.waiting_ns;
  if (!file) return SchedTimes{};
  return times;
}

long thread_named(const std::set<long>& ids, const std::string& name) {
  long found = 0;
  for (long id : ids) {
    std::ifstream file("/proc/self/task/" + std::to_string(id) + "/comm");
    std::string comm;
    if (!std::getline(file, comm) || comm != name) continue;
    if (found != 0) return 0;
    found = id;
  }
  return found;
}

long new_thread(const std::set<long>& before, const std::set<long>& after) {
  long found = 0;
  for (long id : after) {
    if (before.count(id) != 0) continue;
    if (found != 0) return 0;
    found = id;
  }
  return found;
}

}  // namespace exo::bench
