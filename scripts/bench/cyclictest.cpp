#include "scripts/bench/cyclictest.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <vector>

extern char** environ;

namespace exo::bench {
namespace {

/// The program, looked up in PATH (Debian package rt-tests).
constexpr const char* kProgram = "cyclictest";
/// Read size for its output, bytes.
constexpr size_t kReadChunk = 64 * 1024;
/// Characters of its own messages quoted in an error.
constexpr size_t kMaxQuoted = 300;

/// The unsigned number at the start of `text` (after spaces), or false.
bool leading_number(std::string_view text, uint64_t* value) {
  const size_t start = text.find_first_not_of(' ');
  if (start == std::string_view::npos) return false;
  const char* first = text.data() + start;
  const auto [end, error] = std::from_chars(first, text.data() + text.size(), *value);
  return error == std::errc() && end != first;
}

/// A histogram row, "BUCKET COUNT": two unsigned numbers separated by blanks and
/// nothing else (blanks at the ends allowed).
bool histogram_row(std::string_view line, uint64_t* bucket, uint64_t* count) {
  const char* p = line.data();
  const char* end = line.data() + line.size();
  const auto blanks = [&] {
    const char* start = p;
    while (p < end && (*p == ' ' || *p == '\t')) ++p;
    return p != start;
  };
  const auto number = [&](uint64_t* value) {
    const auto [next, error] = std::from_chars(p, end, *value);
    if (error != std::errc() || next == p) return false;
    p = next;
    return true;
  };
  blanks();
  if (!number(bucket) || !blanks() || !number(count)) return false;
  blanks();
  return p == end;
}

/// The number after `prefix` if `line` starts with it.
bool field(std::string_view line, std::string_view prefix, uint64_t* value) {
  return line.substr(0, prefix.size()) == prefix && leading_number(line.substr(prefix.size()), value);
}

/// Calls `visit(line)` for each line of `text` (without its newline) until it returns false.
template <class Visit>
void for_each_line(std::string_view text, Visit&& visit) {
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    if (!visit(text.substr(start, end - start))) return;
    start = end + 1;
  }
}

/// The lines of `text` that are neither histogram rows nor "#" summary lines, the
/// last kMaxQuoted characters of them: what cyclictest said when it failed.
std::string messages_in(std::string_view text) {
  std::string quoted;
  for_each_line(text, [&](std::string_view line) {
    uint64_t number = 0;
    if (line.empty() || line[0] == '#' || leading_number(line, &number)) return true;
    if (!quoted.empty()) quoted += "; ";
    quoted += line;
    return true;
  });
  return quoted.size() <= kMaxQuoted ? quoted : "..." + quoted.substr(quoted.size() - kMaxQuoted);
}

/// cyclictest_command() as argv words.
std::vector<std::string> command_words(const CyclictestOptions& options) {
  return {kProgram, "-q", "-m", "-t", "1",
          "-a", std::to_string(options.cpu),
          "-p", std::to_string(options.priority),
          "-i", std::to_string(options.interval_us),
          "-h", std::to_string(options.buckets),
          "-D", std::to_string(options.seconds)};
}

}  // namespace

std::string cyclictest_command(const CyclictestOptions& options) {
  std::string command;
  for (const std::string& word : command_words(options)) command += (command.empty() ? "" : " ") + word;
  return command;
}

Cyclictest::Cyclictest(const CyclictestOptions& options) : options_(options) {
  std::vector<std::string> words = command_words(options);
  std::vector<char*> argv;
  for (std::string& word : words) argv.push_back(word.data());
  argv.push_back(nullptr);

  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) {
    error_ = std::string("pipe: ") + std::strerror(errno);
    return;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDERR_FILENO);
  const int spawned = posix_spawnp(&pid_, kProgram, &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(fds[1]);
  if (spawned != 0) {
    close(fds[0]);
    pid_ = -1;
    error_ = std::string(kProgram) + ": cannot start: " + std::strerror(spawned) + " (Debian package rt-tests)";
    return;
  }
  output_fd_ = fds[0];
}

Cyclictest::~Cyclictest() {
  if (pid_ > 0) {
    kill(pid_, SIGKILL);
    waitpid(pid_, nullptr, 0);
  }
  if (output_fd_ >= 0) close(output_fd_);
}

Result<LatencyCounts> Cyclictest::finish() {
  if (!error_.empty()) return Status::Error(error_);
  std::string output;
  char chunk[kReadChunk];
  while (true) {
    const ssize_t got = read(output_fd_, chunk, sizeof chunk);
    if (got > 0) {
      output.append(chunk, static_cast<size_t>(got));
    } else if (got == 0 || errno != EINTR) {
      break;
    }
  }
  close(output_fd_);
  output_fd_ = -1;
  int status = 0;
  while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  pid_ = -1;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const std::string how = WIFEXITED(status) ? "exited " + std::to_string(WEXITSTATUS(status))
                                              : "killed by signal " + std::to_string(WTERMSIG(status));
    const std::string said = messages_in(output);
    return Status::Error(std::string(kProgram) + " " + how + (said.empty() ? "" : ": " + said));
  }
  Result<LatencyCounts> counts = parse_cyclictest_histogram(output, options_.buckets);
  if (!counts.ok()) return counts.status().prefixed(kProgram);
  return counts;
}

Result<LatencyCounts> parse_cyclictest_histogram(std::string_view text, size_t buckets) {
  LatencyCounts counts;
  counts.buckets.assign(buckets, 0);
  std::vector<bool> seen(buckets, false);
  size_t rows = 0;
  bool in_histogram = false, has_total = false, has_max = false, has_overflows = false;
  uint64_t total = 0, max_us = 0;
  std::string unexpected;  // the first histogram line that does not fit ("" when none)
  for_each_line(text, [&](std::string_view line) {
    uint64_t bucket = 0;
    if (line == "# Histogram") {
      in_histogram = true;
    } else if (field(line, "# Total:", &total)) {
      has_total = true;
      in_histogram = false;
    } else if (field(line, "# Max Latencies:", &max_us)) {
      has_max = true;
    } else if (field(line, "# Histogram Overflows:", &counts.overflow)) {
      has_overflows = true;
    } else if (in_histogram && leading_number(line, &bucket)) {
      uint64_t count = 0;
      if (!histogram_row(line, &bucket, &count) || bucket >= buckets || seen[bucket]) {
        unexpected = line;
        return false;
      }
      seen[bucket] = true;
      counts.buckets[bucket] = count;
      ++rows;
    }
    return true;
  });
  if (!unexpected.empty()) return Status::Error("unexpected histogram line '" + unexpected + "'");
  if (rows != buckets)
    return Status::Error("histogram has " + std::to_string(rows) + " rows, expected " + std::to_string(buckets));
  if (!has_total) return Status::Error("no '# Total' line");
  if (!has_max) return Status::Error("no '# Max Latencies' line");
  if (!has_overflows) return Status::Error("no '# Histogram Overflows' line");
  if (total != counts.total() - counts.overflow)
    return Status::Error("'# Total: " + std::to_string(total) + "' is not the buckets' sum " +
                         std::to_string(counts.total() - counts.overflow));
  // The maximum must cover the latest counted wake-up: beyond the buckets if any overflowed.
  uint64_t latest_bucket = 0;
  for (size_t i = 0; i < buckets; ++i)
    if (counts.buckets[i] > 0) latest_bucket = i;
  const uint64_t least_max_us = counts.overflow > 0 ? buckets : latest_bucket;
  if (max_us < least_max_us)
    return Status::Error("'# Max Latencies: " + std::to_string(max_us) + "' is below the latest counted wake-up (" +
                         std::to_string(least_max_us) + " us)");
  counts.max_us = static_cast<double>(max_us);
  return counts;
}

}  // namespace exo::bench
