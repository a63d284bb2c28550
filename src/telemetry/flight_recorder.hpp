#pragma once
/// \file
/// The flight recorder of one decimated recording: it holds the stream's output back
/// by `before` ticks, in a bounded buffer of full-rate samples, so that when a fault
/// latches the recording gets every sample from `before` ticks before the fault's tick
/// to `after` ticks after it, not only those of its own rate. Each held sample is
/// decided on when it leaves the buffer: written if its tick is on the stream's
/// decimation grid or within the window of a fault seen by then (every fault that
/// can concern it has arrived, as records come in tick order). The stream's other
/// lines (windows, events, faults, drops) wait behind the samples that came before
/// them, so the recording keeps its order. Runs on the telemetry writer thread
/// (allocates only when it is made and for held non-sample lines). Not real-time.
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "src/telemetry/records.hpp"

namespace exo {

/// Where a FlightRecorder releases encoded lines.
struct RecorderOutput {
  std::string* text = nullptr;  ///< lines are appended here
  uint64_t lines = 0;           ///< lines appended
  uint64_t samples = 0;         ///< of which sample records
};

class FlightRecorder {
 public:
  /// `divisor` (> 1): the stream writes samples whose tick is a multiple of it, with
  /// seq = tick / divisor; `fields`: its SampleField mask; `before_ticks` and
  /// `after_ticks`: the full-rate window around a fault's tick. Holds at most
  /// before_ticks + 1 samples.
  FlightRecorder(uint64_t divisor, uint32_t fields, uint64_t before_ticks, uint64_t after_ticks);

  /// Takes a sample (ticks increasing) and releases the samples older than its tick
  /// minus `before_ticks`, with the lines held behind them.
  void sample(const Sample& sample, RecorderOutput* out);
  /// A fault latched at `tick`: samples within [tick − before, tick + after] are
  /// written at full rate.
  void fault(uint64_t tick);
  /// Where to encode a non-sample line: nullptr when nothing is held (write it
  /// directly), else a held line released after the samples that came before it.
  std::string* line();
  /// Releases everything held (the stream ends).
  void release_all(RecorderOutput* out);

  /// Samples held now.
  size_t held() const { return count_; }

 private:
  struct HeldLine {
    uint64_t samples_before;  ///< samples taken before the line
    std::string text;
  };
  /// Full-rate tick range of one or more faults, inclusive.
  struct Span {
    uint64_t first_tick;
    uint64_t last_tick;
  };

  void release_front(RecorderOutput* out);
  void release_lines(RecorderOutput* out);
  bool in_fault_window(uint64_t tick);

  const uint64_t divisor_;
  const uint32_t fields_;
  const uint64_t before_ticks_;
  const uint64_t after_ticks_;
  std::vector<Sample> ring_;  ///< held samples, oldest at head_
  size_t head_ = 0;
  size_t count_ = 0;
  uint64_t taken_ = 0;     ///< samples taken since the start
  uint64_t released_ = 0;  ///< samples released (written or not) since the start
  std::deque<HeldLine> lines_;
  std::vector<Span> spans_;  ///< windows of the faults seen, not yet passed
};

}  // namespace exo
