#include "commands/sim_task.hpp"

#include "commands/context.hpp"

namespace exo {

// Placeholder until the task library lands: every request is refused.
Status start_sim_task(Context&, const SimTaskRequest& request) {
  return Status::Error("sim task " + std::string(request.name) + ": no task library loaded");
}

std::vector<std::string> sim_task_names(const Context&) { return {}; }

double sim_task_default_load_kg(const Context&, std::string_view) { return -1; }

}  // namespace exo
