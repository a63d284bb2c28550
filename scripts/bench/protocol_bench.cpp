#include "scripts/bench/protocol_bench.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>

extern char** environ;

namespace exo::bench {
namespace {

namespace fs = std::filesystem;

double cpu_seconds(const rusage& usage) {
  const auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

/// The number after the last `"t":` of a line, or -1.
double time_stamp(const std::string& line) {
  const size_t at = line.find("\"t\":");
  if (at == std::string::npos) return -1;
  char* end = nullptr;
  const double t = std::strtod(line.c_str() + at + 4, &end);
  return end == line.c_str() + at + 4 ? -1 : t;
}

}  // namespace

std::string exoctl_beside_self() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return "";
  const fs::path exoctl = self.parent_path() / "exoctl";
  return fs::exists(exoctl, ec) ? exoctl.string() : "";
}

ProtocolRun time_protocol_run(const std::string& exoctl, const std::vector<std::string>& args,
                              const std::string& record_path) {
  ProtocolRun run;
  std::vector<std::string> words = {exoctl};
  words.insert(words.end(), args.begin(), args.end());
  words.push_back("--record");
  words.push_back(record_path);
  std::vector<char*> argv;
  for (std::string& word : words) argv.push_back(word.data());
  argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  rusage before{};
  getrusage(RUSAGE_CHILDREN, &before);
  const auto start = std::chrono::steady_clock::now();
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, exoctl.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) {
    run.error = exoctl + ": cannot start";
    return run;
  }
  int status = 0;
  waitpid(pid, &status, 0);
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  rusage after{};
  getrusage(RUSAGE_CHILDREN, &after);
  run.cpu_s = cpu_seconds(after) - cpu_seconds(before);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    run.error = "exoctl exited " + std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status));
  }
  std::ifstream in(record_path);
  std::string line;
  while (std::getline(in, line)) {
    ++run.records;
    if (const double t = time_stamp(line); t >= 0) run.simulated_s = t;
  }
  std::error_code ec;
  run.file_bytes = fs::file_size(record_path, ec);
  if (ec) run.file_bytes = 0;
  fs::remove(record_path, ec);
  if (run.error.empty() && run.records == 0) run.error = record_path + ": nothing recorded";
  return run;
}

}  // namespace exo::bench
