#include "src/telemetry/sink.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace exo {
namespace {

std::string temp_path(const std::string& name) {
  return std::string(EXO_BINARY_DIR) + "/sink_test_" + std::to_string(::getpid()) + "_" + name;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// Reads what is available on a non-blocking descriptor.
std::string read_available(int fd) {
  std::string text;
  char buffer[4096];
  ssize_t n = 0;
  while ((n = ::read(fd, buffer, sizeof buffer)) > 0) text.append(buffer, static_cast<size_t>(n));
  return text;
}

class Pipe {
 public:
  Pipe() {
    EXPECT_EQ(::pipe2(fds_, O_CLOEXEC), 0);
    ::fcntl(fds_[0], F_SETFL, O_NONBLOCK);
  }
  ~Pipe() {
    close_read();
    ::close(fds_[1]);
  }
  int read_end() const { return fds_[0]; }
  int write_end() const { return fds_[1]; }
  void close_read() {
    if (fds_[0] >= 0) ::close(fds_[0]);
    fds_[0] = -1;
  }

 private:
  int fds_[2] = {-1, -1};
};

/// A reader that goes away must show up as EPIPE, as it does in the program.
class IgnoreSigpipe {
 public:
  IgnoreSigpipe() : previous_(std::signal(SIGPIPE, SIG_IGN)) {}
  ~IgnoreSigpipe() { std::signal(SIGPIPE, previous_); }

 private:
  void (*previous_)(int);
};

TEST(FdSink, BuffersLinesUntilFlush) {
  Pipe pipe;
  FdSink sink(pipe.write_end(), "stdout");
  ASSERT_TRUE(sink.write("{\"a\":1}\n").ok());
  ASSERT_TRUE(sink.write("{\"a\":2}\n").ok());
  EXPECT_EQ(read_available(pipe.read_end()), "");
  ASSERT_TRUE(sink.flush().ok());
  EXPECT_EQ(read_available(pipe.read_end()), "{\"a\":1}\n{\"a\":2}\n");
  EXPECT_FALSE(sink.failed());
  EXPECT_EQ(sink.describe(), "stdout");
}

TEST(FdSink, WritesALargeBufferWithoutWaitingForFlush) {
  Pipe pipe;
  ASSERT_GE(::fcntl(pipe.write_end(), F_SETPIPE_SZ, 4 * FdSink::kFlushBytes),
            static_cast<int>(2 * FdSink::kFlushBytes));
  FdSink sink(pipe.write_end(), "stdout");
  const std::string line(99, 'x');
  size_t lines = 0;
  while (lines * 100 < FdSink::kFlushBytes) {
    ASSERT_TRUE(sink.write(line + "\n").ok());
    ++lines;
  }
  EXPECT_EQ(read_available(pipe.read_end()).size(), lines * 100);
}

TEST(FdSink, BrokenPipeFailsTheSinkWithAOneLineMessage) {
  IgnoreSigpipe ignore;
  Pipe pipe;
  FdSink sink(pipe.write_end(), "stdout");
  pipe.close_read();
  ASSERT_TRUE(sink.write("{}\n").ok());
  const Status status = sink.flush();
  EXPECT_FALSE(status.ok());
  EXPECT_EQ(status.message(), "stdout: broken pipe");
  EXPECT_TRUE(sink.failed());
  EXPECT_EQ(sink.failure(), "stdout: broken pipe");
  EXPECT_EQ(sink.write("{}\n").message(), "stdout: broken pipe");
  EXPECT_EQ(sink.flush().message(), "stdout: broken pipe");
}

TEST(FileSink, CreatesOrTruncatesTheFileAndWritesOnFlush) {
  const std::string path = temp_path("truncate.ndjson");
  {
    std::ofstream old(path);
    old << "previous content that must disappear\n";
  }
  auto opened = FileSink::open(path);
  ASSERT_TRUE(opened.ok()) << opened.status().message();
  FileSink& sink = *opened.value();
  EXPECT_EQ(sink.describe(), "file " + path);
  EXPECT_EQ(read_file(path), "");
  ASSERT_TRUE(sink.write("{\"n\":1}\n").ok());
  ASSERT_TRUE(sink.flush().ok());
  ASSERT_TRUE(sink.write("{\"n\":2}\n").ok());
  ASSERT_TRUE(sink.flush().ok());
  EXPECT_EQ(read_file(path), "{\"n\":1}\n{\"n\":2}\n");
  opened.value().reset();
  std::remove(path.c_str());
}

TEST(FileSink, AnUnopenablePathNamesThePathAndTheReason) {
  const std::string path = temp_path("missing-dir") + "/x.ndjson";
  auto opened = FileSink::open(path);
  ASSERT_FALSE(opened.ok());
  EXPECT_EQ(opened.status().message(), path + ": cannot open: No such file or directory");
}

TEST(FileSink, AFullDeviceFailsTheSinkWithTheReason) {
  auto opened = FileSink::open("/dev/full");
  ASSERT_TRUE(opened.ok()) << opened.status().message();
  FileSink& sink = *opened.value();
  ASSERT_TRUE(sink.write("{}\n").ok());
  const Status status = sink.flush();
  EXPECT_EQ(status.message(), "/dev/full: write failed: No space left on device");
  EXPECT_TRUE(sink.failed());
  EXPECT_EQ(sink.write("{}\n").message(), status.message());
}

/// Limits the size of files this process writes, so that a write stops part-way.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) : previous_signal_(std::signal(SIGXFSZ, SIG_IGN)) {
    ::getrlimit(RLIMIT_FSIZE, &previous_);
    rlimit limit = previous_;
    limit.rlim_cur = bytes;
    EXPECT_EQ(::setrlimit(RLIMIT_FSIZE, &limit), 0);
  }
  ~FileSizeLimit() {
    ::setrlimit(RLIMIT_FSIZE, &previous_);
    std::signal(SIGXFSZ, previous_signal_);
  }

 private:
  rlimit previous_{};
  void (*previous_signal_)(int);
};

TEST(FileSink, AFailedWriteLeavesTheFileEndingAtItsLastCompleteLine) {
  const std::string path = temp_path("limit.ndjson");
  auto opened = FileSink::open(path);
  ASSERT_TRUE(opened.ok()) << opened.status().message();
  FileSink& sink = *opened.value();
  const std::string first = "{\"n\":1}\n";
  const std::string second = "{\"n\":2,\"pad\":\"xxxxxxxxxxxxxxxxxxxxxxxx\"}\n";
  {
    FileSizeLimit limit(first.size() + second.size() / 2);
    ASSERT_TRUE(sink.write(first).ok());
    ASSERT_TRUE(sink.write(second).ok());
    const Status status = sink.flush();
    EXPECT_EQ(status.message(), path + ": write failed: File too large");
  }
  EXPECT_TRUE(sink.failed());
  EXPECT_EQ(read_file(path), first);
  opened.value().reset();
  std::remove(path.c_str());
}

/// Complete lines of at least `bytes` in all.
std::string lines_of_at_least(size_t bytes) {
  std::string text;
  for (int n = 0; text.size() < bytes; ++n) text += "{\"n\":" + std::to_string(n) + ",\"pad\":\"xxxxxxxxxxxxxxxx\"}\n";
  return text;
}

TEST(FileSink, ABigWriteIntoAnEmptyBufferGoesToTheFileAtOnceAfterWhatWasBuffered) {
  const std::string path = temp_path("big.ndjson");
  auto opened = FileSink::open(path);
  ASSERT_TRUE(opened.ok()) << opened.status().message();
  FileSink& sink = *opened.value();
  const std::string big = lines_of_at_least(FileSink::kFlushBytes);
  ASSERT_TRUE(sink.write(big).ok());
  EXPECT_EQ(read_file(path), big);  // no flush needed
  ASSERT_TRUE(sink.write("{\"small\":1}\n").ok());
  ASSERT_TRUE(sink.write(big).ok());  // the buffer was not empty: appended, then flushed, in order
  ASSERT_TRUE(sink.flush().ok());
  EXPECT_EQ(read_file(path), big + "{\"small\":1}\n" + big);
  opened.value().reset();
  std::remove(path.c_str());
}

TEST(FileSink, ABigWriteStoppedPartWayLeavesTheFileEndingAtItsLastCompleteLine) {
  const std::string path = temp_path("big-limit.ndjson");
  auto opened = FileSink::open(path);
  ASSERT_TRUE(opened.ok()) << opened.status().message();
  FileSink& sink = *opened.value();
  const std::string first = "{\"n\":\"first\"}\n";
  ASSERT_TRUE(sink.write(first).ok());
  ASSERT_TRUE(sink.flush().ok());
  const std::string big = lines_of_at_least(FileSink::kFlushBytes);
  const size_t cut = big.size() / 2 + 7;
  {
    FileSizeLimit limit(first.size() + cut);
    EXPECT_EQ(sink.write(big).message(), path + ": write failed: File too large");
  }
  EXPECT_TRUE(sink.failed());
  const std::string written = read_file(path);
  const size_t complete = big.substr(0, cut).rfind('\n') + 1;
  EXPECT_EQ(written, first + big.substr(0, complete));
  opened.value().reset();
  std::remove(path.c_str());
}

TEST(FdSink, ABigWriteIntoAnEmptyBufferGoesToTheDescriptorAtOnce) {
  Pipe pipe;
  ASSERT_GE(::fcntl(pipe.write_end(), F_SETPIPE_SZ, 4 * FdSink::kFlushBytes),
            static_cast<int>(2 * FdSink::kFlushBytes));
  FdSink sink(pipe.write_end(), "stdout");
  const std::string big = lines_of_at_least(FdSink::kFlushBytes);
  ASSERT_TRUE(sink.write(big).ok());
  EXPECT_EQ(read_available(pipe.read_end()), big);
}

/// The lines of `text`, each of which must parse as JSON; `text` must be empty or end
/// with a newline.
size_t count_json_lines(const std::string& text) {
  EXPECT_TRUE(text.empty() || text.back() == '\n') << text;
  std::istringstream lines(text);
  size_t count = 0;
  for (std::string line; std::getline(lines, line); ++count) {
    EXPECT_FALSE(nlohmann::json::parse(line, nullptr, false).is_discarded()) << line;
  }
  return count;
}

TEST(FileSink, AWriteStoppedAnywhereLeavesOnlyCompleteLinesThatParse) {
  // Two batches (two flushes); the second is cut at every byte of its lines in turn.
  const std::string first = "{\"type\":\"header\",\"v\":1}\n";
  const std::string second =
      "{\"type\":\"sample\",\"seq\":0}\n{\"type\":\"sample\",\"seq\":1,\"pad\":\"xx\"}\n"
      "{\"type\":\"end\",\"v\":1}\n";
  for (size_t cut = 0; cut < second.size(); ++cut) {
    SCOPED_TRACE("cut after " + std::to_string(cut) + " bytes of the second batch");
    const std::string path = temp_path("cut.ndjson");
    auto opened = FileSink::open(path);
    ASSERT_TRUE(opened.ok()) << opened.status().message();
    FileSink& sink = *opened.value();
    ASSERT_TRUE(sink.write(first).ok());
    ASSERT_TRUE(sink.flush().ok());
    {
      FileSizeLimit limit(first.size() + cut);
      ASSERT_TRUE(sink.write(second).ok());
      EXPECT_FALSE(sink.flush().ok());
    }
    EXPECT_TRUE(sink.failed());
    opened.value().reset();
    const std::string text = read_file(path);
    // The file holds the first batch and the second's lines that fitted whole.
    const size_t kept = second.rfind('\n', cut == 0 ? 0 : cut - 1);
    const std::string expected =
        first + (kept == std::string::npos || cut == 0 ? "" : second.substr(0, kept + 1));
    EXPECT_EQ(text, expected);
    EXPECT_GE(count_json_lines(text), 1u);
    std::remove(path.c_str());
  }
}

TEST(FileSink, AFailedSinkNeitherWritesNorTruncatesAnyMore) {
  const std::string path = temp_path("after.ndjson");
  auto opened = FileSink::open(path);
  ASSERT_TRUE(opened.ok()) << opened.status().message();
  FileSink& sink = *opened.value();
  const std::string line = "{\"n\":1}\n";
  ASSERT_TRUE(sink.write(line).ok());
  {
    FileSizeLimit limit(line.size() + 3);
    ASSERT_TRUE(sink.write(line).ok());
    EXPECT_FALSE(sink.flush().ok());
  }
  EXPECT_FALSE(sink.write(line).ok());
  EXPECT_FALSE(sink.flush().ok());
  EXPECT_EQ(read_file(path), line);
  opened.value().reset();
  std::remove(path.c_str());
}

}  // namespace
}  // namespace exo
