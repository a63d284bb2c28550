#include "src/telemetry/flight_recorder.hpp"

#include <algorithm>
#include <limits>

#include "src/telemetry/ndjson_encoder.hpp"

namespace exo {

FlightRecorder::FlightRecorder(uint64_t divisor, uint32_t fields, uint64_t before_ticks,
                               uint64_t after_ticks)
    : divisor_(divisor),
      fields_(fields),
      before_ticks_(before_ticks),
      after_ticks_(after_ticks),
      ring_(before_ticks + 1) {}

void FlightRecorder::sample(const Sample& sample, RecorderOutput* out) {
  while (count_ > 0 && ring_[head_].tick + before_ticks_ < sample.tick) release_front(out);
  if (count_ == ring_.size()) release_front(out);  // ticks closer than one apart: stay bounded
  ring_[(head_ + count_) % ring_.size()] = sample;
  ++count_;
  ++taken_;
  release_lines(out);
}

void FlightRecorder::fault(uint64_t tick) {
  const uint64_t first = tick > before_ticks_ ? tick - before_ticks_ : 0;
  const uint64_t last = tick > std::numeric_limits<uint64_t>::max() - after_ticks_
                            ? std::numeric_limits<uint64_t>::max()
                            : tick + after_ticks_;
  for (Span& span : spans_) {
    if (first <= span.last_tick + 1 && span.first_tick <= last + 1) {
      span.first_tick = std::min(span.first_tick, first);
      span.last_tick = std::max(span.last_tick, last);
      return;
    }
  }
  spans_.push_back({first, last});
}

std::string* FlightRecorder::line() {
  if (count_ == 0 && lines_.empty()) return nullptr;
  lines_.push_back({taken_, {}});
  return &lines_.back().text;
}

void FlightRecorder::release_all(RecorderOutput* out) {
  while (count_ > 0) release_front(out);
  release_lines(out);
}

void FlightRecorder::release_front(RecorderOutput* out) {
  release_lines(out);
  const Sample& sample = ring_[head_];
  const bool on_grid = sample.tick % divisor_ == 0;
  if (on_grid || in_fault_window(sample.tick)) {
    encode_sample(sample, sample.tick / divisor_, fields_, out->text, /*recorder=*/!on_grid);
    ++out->lines;
    ++out->samples;
  }
  head_ = (head_ + 1) % ring_.size();
  --count_;
  ++released_;
}

void FlightRecorder::release_lines(RecorderOutput* out) {
  while (!lines_.empty() && lines_.front().samples_before <= released_) {
    out->text->append(lines_.front().text);
    ++out->lines;
    lines_.pop_front();
  }
}

bool FlightRecorder::in_fault_window(uint64_t tick) {
  if (spans_.empty()) return false;
  std::erase_if(spans_, [tick](const Span& span) { return span.last_tick < tick; });
  return std::any_of(spans_.begin(), spans_.end(),
                     [tick](const Span& span) { return span.first_tick <= tick; });
}

}  // namespace exo
