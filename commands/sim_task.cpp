#include "commands/sim_task.hpp"

#include <cmath>
#include <memory>

#include "commands/context.hpp"
#include "src/core/number_text.hpp"
#include "src/core/rng.hpp"
#include "src/hal/sim/task_library.hpp"
#include "src/model/arm_model_profile.hpp"

namespace exo {
uint64_t sim_subject_seed(const Context& c) { return Rng::derive(c.seed(), std::string_view(c.subject_id)); }

Status start_sim_task(Context& c, const SimTaskRequest& request) {
  const std::string what = "sim task " + std::string(request.name);
  if (c.tasks == nullptr) return Status::Error(what + ": no task library loaded");
  if (!c.simulated_hardware()) return Status::Error(what + ": the hardware backend is not the simulator");
  Result<Anthropometry> anthropometry = anthropometry_from_profile(c.profile());
  if (!anthropometry.ok()) return anthropometry.status().prefixed(what);
  Result<ArmModelConfig> arm = arm_model_config_from_profile(c.profile());
  if (!arm.ok()) return arm.status().prefixed(what);

  TaskRequest task;
  task.name = request.name;
  task.seconds = request.seconds;
  task.load_kg = request.load_kg;
  task.subject_seed = sim_subject_seed(c);
  task.trial_seed = Rng::derive(task.subject_seed, c.tasks_started + 1);
  task.anthropometry = anthropometry.value();
  task.arm = arm.value();
  Result<Trace> synthesized = c.tasks->synthesize(task);
  if (!synthesized.ok()) return synthesized.status().prefixed("sim");
  auto trace = std::make_unique<Trace>(std::move(synthesized.value()));

  const double min_deg = c.profile().value("subject.angle_min_deg");
  const double max_deg = c.profile().value("subject.angle_max_deg");
  for (const std::vector<double>& column : trace->theta_deg)
    for (double angle_deg : column)
      if (angle_deg < min_deg || angle_deg > max_deg)
        return Status::Error(what + ": angle " + number_text(angle_deg) + " deg leaves the simulator's [" +
                             number_text(min_deg) + ", " + number_text(max_deg) + "] deg");

  LoopCommand command;
  command.kind = CommandKind::kSimTrace;
  command.arms = ArmMask::both();
  command.trace = trace.get();
  if (Status s = c.send(command); !s) return s.prefixed(what);
  c.keep_trace(std::move(trace), c.stamp(), /*covers_all=*/true);
  ++c.tasks_started;
  return Status::Ok();
}

std::vector<std::string> sim_task_names(const Context& c) {
  return c.tasks == nullptr ? std::vector<std::string>{} : c.tasks->names();
}

double sim_task_default_load_kg(const Context& c, std::string_view name) {
  const TaskSpec* spec = c.tasks == nullptr ? nullptr : c.tasks->find(name);
  return spec == nullptr ? -1 : spec->load_kg;
}

double sim_task_default_seconds(const Context& c, std::string_view name) {
  const TaskSpec* spec = c.tasks == nullptr ? nullptr : c.tasks->find(name);
  return spec == nullptr ? -1 : spec->seconds;
}

double sim_task_max_load_kg(const Context& c) { return c.tasks == nullptr ? -1 : c.tasks->config().max_load_kg; }

}  // namespace exo
