#pragma once
/// \file
/// The run: inputs built once, work sizes calibrated once, then the interleaved
/// repetitions, each taking every measurement once in a fixed order (H-PULSE: kernel,
/// device step, fill, loop off, empty loop, loop with telemetry, update, sim; Flexos:
/// kernel, device step, fill, loop off, loop with telemetry, update, sim; encoder,
/// nlohmann, nlohmann dump-only, file sink, replay, replay from CSV); then, without
/// --quick, one whole protocol run of the program (figure 5).
#include <functional>
#include <string>

#include "scripts/bench/hpulse_rig.hpp"
#include "scripts/bench/results.hpp"
#include "src/algo/adaptive_algorithm.hpp"
#include "src/config/profile.hpp"

namespace exo::bench {

struct Plan {
  const Profile* profile = nullptr;  ///< checked: configures the device and the simulator
  /// The Flexos profile (figure 4's Flexos rows); nullptr: those are aborted.
  const Profile* flexos_profile = nullptr;
  AdaptiveConfig algo;               ///< the profile's algorithm constants (for the replay)
  Scenario scenario;
  bool quick = false;                ///< shorter measurements
  int runs = 0;                      ///< repetitions
  /// Figure 5: the exoctl program and the protocol it runs ("" exoctl: not measured).
  std::string exoctl;
  std::string protocol;
};

/// Fills results->sizes and results->q; `progress` gets a line per stage.
void measure(const Plan& plan, Results* results, const std::function<void(const std::string&)>& progress);

}  // namespace exo::bench
