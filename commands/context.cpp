#include "commands/context.hpp"

#include "commands/progress.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>

namespace exo {

Context::Context(ControlLoop& loop, TelemetryWriter& writer, const ParamTable& params, Profile profile,
                 ProfileCheck check, uint64_t seed)
    : loop_(loop), writer_(writer), params_(params), profile_(std::move(profile)), check_(check), seed_(seed) {
  lead_ticks_ = static_cast<uint64_t>(std::llround(profile_.value("loop.command_lead_s") * loop_.rate_Hz()));
  timeline_ = lead_ticks_;
}

uint64_t Context::stamp() const {
  if (fast()) return timeline_;
  return std::max(timeline_, loop_.completed() + 1);
}

Status Context::send(LoopCommand command) {
  command.apply_tick = stamp();
  if (!loop_.enqueue(command)) return Status::Error("command queue full; try again");
  return Status::Ok();
}

Status Context::wait(double seconds) {
  const auto ticks = static_cast<uint64_t>(std::llround(seconds * rate_Hz()));
  timeline_ = stamp() + ticks;
  const uint64_t goal = fast() ? timeline_ : (timeline_ > lead_ticks_ ? timeline_ - lead_ticks_ : 0);
  const auto slice = static_cast<uint64_t>(
      std::max<long long>(1, std::llround((fast() ? kWaitSlice_s : kRealWaitSlice_s) * rate_Hz())));
  // Slicing changes nothing the loop computes: in --fast it runs the same ticks with the
  // same stamped commands, only stopping at more horizons on the way.
  while (true) {
    if (interrupt_signal.load(std::memory_order_acquire) != 0) {
      // The rest of the wait is dropped: the next commands apply where the loop is now.
      timeline_ = std::min(timeline_, fast() ? loop_.completed() : loop_.completed() + lead_ticks_);
      return Status::Error("interrupted");
    }
    const uint64_t next = std::min(goal, loop_.completed() + slice);
    if (fast()) loop_.set_horizon(next);
    loop_.wait_completed(next);
    if (!loop_.running()) return Status::Error("the control loop has stopped");
    if (progress != nullptr) progress->during_wait(*this);
    if (loop_.completed() >= goal) break;
  }
  return Status::Ok();
}

void Context::finish() {
  if (finished_) return;
  finished_ = true;
  if (loop_.running()) {
    LoopCommand stop;
    stop.kind = CommandKind::kStop;
    stop.apply_tick = stamp();
    // A full queue drains only while the loop runs: in --fast, let it run past the stamp.
    while (!loop_.enqueue(stop)) {
      // One reading of the loop's progress for both: read twice, the loop could reach
      // the horizon in between and the wait would be for a tick that never comes.
      const uint64_t completed = loop_.completed();
      loop_.set_horizon(std::max(stop.apply_tick, completed) + 1);
      loop_.wait_completed(completed + 1);
    }
    // The stop ends the loop at the first tick at or after its stamp, so no horizon is
    // needed any more (one computed from completed() could fall short when the loop is
    // between applying a tick's commands and completing that tick).
    loop_.set_horizon(UINT64_MAX);
  }
  loop_.join();
  writer_.stop();
}

void Context::keep_trace(std::unique_ptr<Trace> trace, uint64_t apply_tick, bool covers_all) {
  traces_.push_back({apply_tick, covers_all, std::move(trace)});
  // The loop has applied a command stamped T once it has completed tick T.
  const uint64_t completed = loop_.completed();
  size_t first_needed = 0;
  for (size_t i = 1; i < traces_.size(); ++i)
    if (traces_[i].covers_all && traces_[i].apply_tick < completed) first_needed = i;
  traces_.erase(traces_.begin(), traces_.begin() + static_cast<std::ptrdiff_t>(first_needed));
}

std::vector<std::pair<std::string, double>> Context::calibration_values() const {
  if (profile_.device != "flexos") return {};
  const FlexosStatus status = loop_.status().sample.flexos;
  if (!status.calibrated) return {};
  return {{"trunk_offset_deg", status.trunk_offset_deg},
          {"left_arm_zero_deg", status.arm_offset_deg[0]},
          {"right_arm_zero_deg", status.arm_offset_deg[1]}};
}

bool Context::device_enabled() {
  if (!enabled) return false;
  const SafetyStatus safety = loop_.status().safety;
  if (safety.state == SafetyState::kFault || safety.state == SafetyState::kStopping ||
      safety.faults_total > faults_at_enable)
    enabled = false;
  return enabled;
}

std::ostream& Context::out() { return stdout_streaming ? std::cerr : std::cout; }
std::ostream& Context::err() { return std::cerr; }

}  // namespace exo
