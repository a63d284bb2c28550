#pragma once
/// \file
/// Starting a task of the simulated subject from the console (`sim task`, `trial`,
/// `stand`, `rest`): the task library synthesises the trajectory on the console
/// thread and the loop plays it as a trace. Not real-time.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "src/core/status.hpp"

namespace exo {

class Context;

/// What to start.
struct SimTaskRequest {
  std::string_view name;   ///< a task of the library (`A`..`F`, `rom`, ..., `stand`, `rest`)
  double seconds = 0;      ///< duration, s (> 0)
  /// Load (box mass) the subject handles, kg; negative: the task's default.
  double load_kg = -1;
};

/// Makes the simulated subject perform the task from the session timeline's present
/// tick for `seconds` (the subject then holds the task's last posture). The
/// trajectory's seed derives from the session seed, the subject id and
/// `tasks_started`, so the same script and seed give the same motion. Errors (no task
/// library, unknown task, bad duration or load, not the simulator) change nothing.
Status start_sim_task(Context& c, const SimTaskRequest& request);

/// Names of the tasks `start_sim_task` accepts, in the library's order (for
/// completion and protocol checks); empty when no library is loaded.
std::vector<std::string> sim_task_names(const Context& c);

/// The task's default load, kg (0 for tasks without one); negative when unknown.
double sim_task_default_load_kg(const Context& c, std::string_view name);

/// The task's default duration, s (`task.NAME.seconds`); negative when unknown.
double sim_task_default_seconds(const Context& c, std::string_view name);

/// The heaviest load `sim task --load-kg` and `sim load` accept, kg (`load.max_kg` of
/// the task library); negative when no library is loaded.
double sim_task_max_load_kg(const Context& c);

/// The seed of the present subject's variability: the session seed and the subject
/// id (FNV-1a), shared by every task of that subject in the session.
uint64_t sim_subject_seed(const Context& c);

}  // namespace exo
