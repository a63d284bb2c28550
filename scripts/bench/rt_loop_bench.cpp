#include "scripts/bench/rt_loop_bench.hpp"

#include <fcntl.h>
#include <sched.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstring>
#include <string_view>

#include "exo/version.hpp"
#include "scripts/bench/hpulse_rig.hpp"
#include "src/core/rng.hpp"
#include "src/telemetry/recording_header.hpp"
#include "src/telemetry/sink.hpp"

namespace exo::bench {
namespace {

using Clock = std::chrono::steady_clock;

/// IMU averaging before the device may be enabled, s (the subject stands still).
constexpr double kCalibration_s = 0.5;
/// Longest wait for the calibration, or for the supervisor to enable (a guard against
/// hanging, not a timing figure).
constexpr auto kSetupGuard = std::chrono::seconds(10);
/// Poll period of the console side while it waits for the loop.
constexpr auto kPoll = std::chrono::milliseconds(1);
/// Poll period of a stalled reader waiting for the end of its stall.
constexpr auto kStallPoll = std::chrono::milliseconds(10);
/// The harmless commands' random gaps, s: "every few milliseconds".
constexpr double kCommandGapMin_s = 0.002;
constexpr double kCommandGapMax_s = 0.010;
/// Read size of the pipe's reader, bytes (a Linux pipe's default capacity).
constexpr size_t kReadChunk = 64 * 1024;

/// The number after `key` in `line`, or false.
bool number_after(std::string_view line, std::string_view key, uint64_t* value) {
  const size_t at = line.find(key);
  if (at == std::string_view::npos) return false;
  const char* first = line.data() + at + key.size();
  const auto [end, error] = std::from_chars(first, line.data() + line.size(), *value);
  return error == std::errc() && end != first;
}

bool starts_with(std::string_view text, std::string_view prefix) { return text.substr(0, prefix.size()) == prefix; }

/// Polls `done` until it holds (true) or kSetupGuard has passed (false).
template <class Done>
bool wait_for(Done done) {
  const auto deadline = Clock::now() + kSetupGuard;
  while (!done()) {
    if (Clock::now() > deadline) return false;
    std::this_thread::sleep_for(kPoll);
  }
  return true;
}

}  // namespace

/// Reads the stream's NDJSON lines from the pipe on its own CPU until end of file,
/// keeping the samples' seq and each arm's window k in order and summing the drops
/// records; a stalled reader stops reading for a stretch of loop time.
struct RtLoop::Reader {
  int fd = -1;
  int cpu = 0;
  const ControlLoop* loop = nullptr;
  bool stalls = false;
  uint64_t stall_start_tick = 0, stall_end_tick = 0;
  std::thread thread;
  // Written by the thread, read after join().
  PipeAccounting accounting;
  uint64_t next_seq = 0;             ///< the tick the next sample should carry
  std::array<uint64_t, 2> next_k{};  ///< the next window index, left and right
  std::string error;

  ~Reader() {
    if (fd >= 0) close(fd);
  }

  void run() {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    if (sched_setaffinity(0, sizeof set, &set) != 0)
      error = "pinning the pipe's reader to CPU " + std::to_string(cpu) + " refused: " + std::strerror(errno);
    std::string pending;
    char chunk[kReadChunk];
    bool stalled = false;
    while (true) {
      if (stalls && !stalled && loop->completed() >= stall_start_tick) {
        stalled = true;
        while (loop->running() && loop->completed() < stall_end_tick) std::this_thread::sleep_for(kStallPoll);
      }
      const ssize_t got = read(fd, chunk, sizeof chunk);
      if (got < 0 && errno == EINTR) continue;
      if (got <= 0) break;
      pending.append(chunk, static_cast<size_t>(got));
      size_t start = 0;
      for (size_t end; (end = pending.find('\n', start)) != std::string::npos; start = end + 1)
        line(std::string_view(pending).substr(start, end - start));
      pending.erase(0, start);
    }
    if (!pending.empty()) ++accounting.malformed;  // an incomplete last line
  }

  void line(std::string_view text) {
    ++accounting.lines;
    uint64_t value = 0;
    if (starts_with(text, R"({"type":"sample")")) {
      ++accounting.samples;
      if (!number_after(text, R"("seq":)", &value) || value < next_seq) {
        ++accounting.malformed;
        return;
      }
      accounting.ticks_absent += value - next_seq;
      next_seq = value + 1;
    } else if (starts_with(text, R"({"type":"window","arm":")")) {
      const size_t arm = starts_with(text, R"({"type":"window","arm":"left")") ? 0 : 1;
      if (!number_after(text, R"("k":)", &value) || value < next_k[arm]) {
        ++accounting.malformed;
        return;
      }
      accounting.windows_missing += value - next_k[arm];
      next_k[arm] = value + 1;
    } else if (starts_with(text, R"({"type":"drops")")) {
      if (number_after(text, R"("dropped":)", &value)) accounting.drops_reported += value;
      else ++accounting.malformed;
    }
  }
};

RtLoop::RtLoop(const RtLoopSpec& spec) : spec_(spec), rig_(make_simulated_rig("flexos", spec.seed)) {
  configured_ = rig_->configure(*spec.profile);
  if (!configured_) return;
  rate_Hz_ = spec.profile->value("loop.rate_Hz");
  LoopOptions options;
  options.rate_Hz = rate_Hz_;
  options.simulated_clock = false;
  // Skip missed periods, as on hardware and as cyclictest does (exoctl paces a
  // simulated plant with kCatchUp instead, so that a run equals --fast).
  options.overrun_policy = OverrunPolicy::kSkip;
  options.want_fifo = true;
  options.fifo_priority = spec.fifo_priority;
  options.want_mlock = true;
  options.cpu = spec.cpu;
  options.ring_capacity = spec.ring_capacity;
  // Supervised as exoctl runs it: safety_config_from_profile(), checked by configure_rig.
  options.safety = rig_->runtime.safety;
  loop_ = std::make_unique<ControlLoop>(*rig_->device, *rig_->hal, rig_->params, options);
  writer_ = std::make_unique<TelemetryWriter>(loop_->ring(), loop_->dropped(), rate_Hz_);
  if (spec.telemetry == TelemetryMode::kOff) return;

  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) {
    error_ = std::string("pipe: ") + std::strerror(errno);
    return;
  }
  pipe_write_fd_ = fds[1];
  reader_ = std::make_unique<Reader>();
  reader_->fd = fds[0];
  reader_->cpu = spec.reader_cpu;
  reader_->loop = loop_.get();
  reader_->stalls = spec.telemetry == TelemetryMode::kStalledPipe;
  reader_->stall_start_tick = static_cast<uint64_t>(std::llround(spec.stall_start_s * rate_Hz_));
  reader_->stall_end_tick = static_cast<uint64_t>(std::llround(spec.stall_end_s * rate_Hz_));
  StreamConfig config;
  config.rate_Hz = rate_Hz_;
  // Every field a Flexos sample fills, as `telemetry start` writes by default
  // (commands/cmd_telemetry.cpp).
  config.fields = kFlexosSampleFields | kFieldLevelCmd;
  RecordingHeader header;
  header.version = kVersion;
  header.device = rig_->device->name();
  header.loop_rate_Hz = rate_Hz_;
  header.rate_Hz = config.rate_Hz;
  header.fields = config.fields;
  header.profile = spec.profile;
  header.seed = spec.seed;
  loop_->want_samples(true);
  if (writer_->add_stream(std::make_unique<FdSink>(pipe_write_fd_, "pipe"), config, encode_header(header)) == 0)
    error_ = "telemetry stream refused";
}

RtLoop::~RtLoop() {
  if (configured_) shutdown();
}

Status RtLoop::start() {
  if (!configured_) return configured_;
  if (!error_.empty()) return Status::Error(error_);
  writer_->start();
  if (reader_) reader_->thread = std::thread([reader = reader_.get()] { reader->run(); });
  loop_->start();
  return Status::Ok();
}

LoopCommand RtLoop::stamped(LoopCommand command) const {
  command.apply_tick = loop_->completed() + 1;
  return command;
}

void RtLoop::send(const LoopCommand& command) {
  if (!loop_->enqueue(stamped(command)) && error_.empty()) error_ = "command queue full during the setup";
}

Status RtLoop::assist() {
  LoopCommand calibrate;
  calibrate.kind = CommandKind::kCalibrateImu;
  calibrate.value = kCalibration_s;
  send(calibrate);
  const auto calibrated = [&] {
    const FlexosStatus flexos = loop_->status().sample.flexos;
    return flexos.calibrations > 0 && !flexos.calibrating;
  };
  if (!wait_for(calibrated) || !loop_->status().sample.flexos.calibrated) {
    error_ = std::string("IMU calibration failed: ") + loop_->status().sample.flexos.calibration_result.data();
    return Status::Error(error_);
  }
  send(sine_command(Scenario{}));
  send(enable_command());
  send(adaptive_mode_command());
  if (!wait_for([&] { return loop_->status().safety.state == SafetyState::kEnabled; })) {
    error_ = std::string("the supervisor did not enable the device: ") +
             std::string(safety_state_name(loop_->status().safety.state));
    return Status::Error(error_);
  }
  if (!error_.empty()) return Status::Error(error_);
  feed_forward_ = loop_->status().sample.flexos.feed_forward;
  if (spec_.command_traffic) commands_ = std::thread([this] { command_traffic(); });
  return Status::Ok();
}

void RtLoop::command_traffic() {
  // The feed-forward switched to the state it is in: applied by the device (one bool
  // set, an event record), it changes nothing the loop computes.
  LoopCommand command;
  command.kind = CommandKind::kFeedForward;
  command.flag = feed_forward_;
  Rng rng(spec_.command_seed);
  auto next = Clock::now();
  while (!stop_commands_.load(std::memory_order_acquire)) {
    next += std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(rng.uniform(kCommandGapMin_s, kCommandGapMax_s)));
    std::this_thread::sleep_until(next);
    if (loop_->enqueue(stamped(command))) ++queued_;
    else ++refused_;
  }
}

void RtLoop::run_until(double seconds) {
  loop_->wait_completed(static_cast<uint64_t>(std::llround(seconds * rate_Hz_)));
}

void RtLoop::shutdown() {
  stop_commands_.store(true, std::memory_order_release);
  if (commands_.joinable()) commands_.join();
  loop_->stop();
  writer_->stop();
  if (pipe_write_fd_ >= 0) close(pipe_write_fd_);  // the reader sees the end of the stream
  pipe_write_fd_ = -1;
  if (reader_ && reader_->thread.joinable()) reader_->thread.join();
}

RtLoopRun RtLoop::finish() {
  RtLoopRun run;
  if (!configured_) {
    run.error = configured_.message();
    return run;
  }
  shutdown();
  const LoopStatus status = loop_->status();
  run.grant = loop_->rt_grant();
  run.latency = counts_of(*loop_->wake_latency());
  run.ticks = status.ticks_completed;
  run.skipped_periods = status.overruns;
  run.allocations = status.loop_allocations;
  run.minor_faults = status.loop_minor_faults;
  run.dropped = loop_->dropped().load();
  run.assisting_at_end = status.safety.state == SafetyState::kEnabled;
  run.commands_queued = queued_;
  run.commands_refused = refused_;
  run.command_latency_p50_ticks = status.command_latency_p50_ticks;
  run.command_latency_p999_ticks = status.command_latency_p999_ticks;
  run.command_latency_max_ticks = status.command_latency_max_ticks;
  run.commands_applied = status.commands_applied;
  run.error = error_;
  if (reader_) {
    run.pipe = reader_->accounting;
    // The samples' ticks after the last one received.
    if (run.ticks > reader_->next_seq) run.pipe.ticks_absent += run.ticks - reader_->next_seq;
    if (run.error.empty()) run.error = reader_->error;
    const std::vector<StreamInfo> streams = writer_->list();
    if (run.error.empty() && !streams.empty() && streams.front().failed) run.error = streams.front().message;
  }
  if (run.error.empty() && feed_forward_ != status.sample.flexos.feed_forward)
    run.error = "the harmless commands changed the feed-forward";
  return run;
}

}  // namespace exo::bench
