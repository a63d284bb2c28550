#include "src/telemetry/sink.hpp"

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

namespace exo {
namespace {

// Writes all of [data, data + size) to fd, retrying on EINTR and partial writes and
// waiting for a non-blocking descriptor to drain. Returns 0 or the errno that stopped
// it; *written receives the bytes that did reach the descriptor.
int write_all(int fd, const char* data, size_t size, size_t* written) {
  *written = 0;
  while (*written < size) {
    const ssize_t n = ::write(fd, data + *written, size - *written);
    if (n >= 0) {
      *written += static_cast<size_t>(n);
      continue;
    }
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) {
      pollfd ready{fd, POLLOUT, 0};
      if (::poll(&ready, 1, -1) >= 0 || errno == EINTR) continue;
    }
    return errno;
  }
  return 0;
}

}  // namespace

Status Sink::fail(std::string message) {
  failed_ = true;
  failure_ = std::move(message);
  return failure_status();
}

FdSink::FdSink(int fd, std::string name) : fd_(fd), name_(std::move(name)) {}

Status FdSink::write(std::string_view bytes) {
  if (failed()) return failure_status();
  if (buffer_.empty() && bytes.size() >= kFlushBytes) return write_out(bytes);
  buffer_.append(bytes);
  return buffer_.size() >= kFlushBytes ? flush() : Status::Ok();
}

Status FdSink::flush() {
  if (failed()) return failure_status();
  const Status status = write_out(buffer_);
  buffer_.clear();
  return status;
}

Status FdSink::write_out(std::string_view bytes) {
  size_t written = 0;
  const int error = write_all(fd_, bytes.data(), bytes.size(), &written);
  if (error == EPIPE) return fail(name_ + ": broken pipe");
  if (error != 0) return fail(name_ + ": write failed: " + std::strerror(error));
  return Status::Ok();
}

Result<std::unique_ptr<FileSink>> FileSink::open(const std::string& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return Status::Error(path + ": cannot open: " + std::strerror(errno));
  return std::unique_ptr<FileSink>(new FileSink(fd, path));
}

FileSink::FileSink(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}

FileSink::~FileSink() { close_file(); }

void FileSink::close_file() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

Status FileSink::write(std::string_view bytes) {
  if (failed()) return failure_status();
  if (buffer_.empty() && bytes.size() >= kFlushBytes) return write_out(bytes);
  buffer_.append(bytes);
  return buffer_.size() >= kFlushBytes ? flush() : Status::Ok();
}

Status FileSink::flush() {
  if (failed()) return failure_status();
  const Status status = write_out(buffer_);
  buffer_.clear();
  return status;
}

Status FileSink::write_out(std::string_view bytes) {
  size_t written = 0;
  const int error = write_all(fd_, bytes.data(), bytes.size(), &written);
  const size_t last_newline = bytes.substr(0, written).rfind('\n');
  if (last_newline != std::string_view::npos) complete_bytes_ = file_bytes_ + last_newline + 1;
  file_bytes_ += written;
  if (error == 0) return Status::Ok();
  // Drop a partly written line so that the file ends with its last complete record.
  std::string message = path_ + ": write failed: " + std::strerror(error);
  if (file_bytes_ > complete_bytes_ &&
      ::ftruncate(fd_, static_cast<off_t>(complete_bytes_)) != 0) {
    message += " (last line left incomplete)";
  }
  close_file();
  return fail(std::move(message));
}

}  // namespace exo
