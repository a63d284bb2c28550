#pragma once
/// \file
/// The isometric task's path (Flexos paper, Sec. III-C): the subject holds the box
/// with the arms at the target; the hold drifts slowly (each hold draws its own drift
/// rate), and when the posture leaves target ± tolerance the experimenter's feedback
/// brings it back after a reaction delay, along a minimum-jerk correction, to the
/// target with a small scatter. Not real-time.
#include <cstddef>
#include <vector>

#include "src/core/rng.hpp"
#include "src/hal/sim/task_spec.hpp"

namespace exo {

/// The common path of both arms, deg, for `samples` samples of `dt_s`. The hold
/// starts at target + `offset_deg`; `pace` scales the reaction and correction times.
std::vector<double> isometric_path(const TaskSpec& spec, double offset_deg, double pace, Rng& rng,
                                   size_t samples, double dt_s);

}  // namespace exo
