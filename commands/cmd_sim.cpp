// sim hold|sine|trace|noise: what the simulated subject does.
#include "commands/arg_parse.hpp"
#include "commands/builtin_commands.hpp"
#include "commands/context.hpp"
#include "src/offline/trace_reader.hpp"

namespace exo {
namespace {

constexpr std::string_view kSimWords[] = {"hold", "sine", "trace", "noise", "trunk"};
constexpr std::string_view kArmWords[] = {"left", "right", "both"};

struct AngleRange {
  double min_deg, max_deg;
};

AngleRange angle_range(const Context& c) {
  return {c.profile().value("subject.angle_min_deg"), c.profile().value("subject.angle_max_deg")};
}

Result<ArmMask> optional_arms(std::span<const std::string_view> args, size_t at, const char* what) {
  if (args.size() > at + 1) return Status::Error(std::string(what) + ": too many arguments");
  Result<ArmMask> arms = parse_arms(args.size() > at ? std::optional(args[at]) : std::nullopt);
  if (!arms.ok()) return arms.status().prefixed(what);
  return arms;
}

Status sim_hold(Context& c, std::span<const std::string_view> args) {
  if (args.size() < 2) return Status::Error("sim hold: expected DEG [left|right|both]");
  const AngleRange range = angle_range(c);
  Result<double> angle = parse_in_range(args[1], "sim hold", range.min_deg, range.max_deg, "deg");
  if (!angle.ok()) return angle.status();
  Result<ArmMask> arms = optional_arms(args, 2, "sim hold");
  if (!arms.ok()) return arms.status();
  LoopCommand command;
  command.kind = CommandKind::kSimHold;
  command.arms = arms.value();
  command.a = angle.value();
  return c.send(command).prefixed("sim hold");
}

Status sim_sine(Context& c, std::span<const std::string_view> args) {
  if (args.size() < 4) return Status::Error("sim sine: expected MEAN_DEG AMP_DEG PERIOD_S [left|right|both]");
  const AngleRange range = angle_range(c);
  Result<double> mean = parse_in_range(args[1], "sim sine MEAN_DEG", range.min_deg, range.max_deg, "deg");
  if (!mean.ok()) return mean.status();
  Result<double> amplitude = parse_in_range(args[2], "sim sine AMP_DEG", 0.0, range.max_deg - range.min_deg, "deg");
  if (!amplitude.ok()) return amplitude.status();
  Result<double> period = parse_number(args[3], "sim sine PERIOD_S");
  if (!period.ok()) return period.status();
  if (period.value() <= 0) return Status::Error("sim sine PERIOD_S: must be positive");
  if (mean.value() - amplitude.value() < range.min_deg || mean.value() + amplitude.value() > range.max_deg)
    return Status::Error("sim sine: " + number_text(mean.value()) + " ± " + number_text(amplitude.value()) +
                         " deg leaves [" + number_text(range.min_deg) + ", " + number_text(range.max_deg) + "] deg");
  Result<ArmMask> arms = optional_arms(args, 4, "sim sine");
  if (!arms.ok()) return arms.status();
  LoopCommand command;
  command.kind = CommandKind::kSimSine;
  command.arms = arms.value();
  command.a = mean.value();
  command.b = amplitude.value();
  command.c = period.value();
  return c.send(command).prefixed("sim sine");
}

Status sim_trace(Context& c, std::span<const std::string_view> args) {
  if (args.size() < 2) return Status::Error("sim trace: expected FILE [left|right|both]");
  Result<ArmMask> arms = optional_arms(args, 2, "sim trace");
  if (!arms.ok()) return arms.status();
  TraceResult read = read_trace(std::string(args[1]));
  if (!read.ok()) return Status::Error(read.error.message);
  auto trace = std::make_unique<Trace>(std::move(read.trace));
  const AngleRange range = angle_range(c);
  for (Arm arm : kArms) {
    if (!arms.value().has(arm)) continue;
    if (!trace->has(arm))
      return Status::Error(std::string(args[1]) + ": no angle column for the " + std::string(arm_name(arm)) + " arm");
    for (double angle_deg : trace->theta_deg[static_cast<size_t>(index(arm))])
      if (angle_deg < range.min_deg || angle_deg > range.max_deg)
        return Status::Error(std::string(args[1]) + ": angle " + number_text(angle_deg) + " deg leaves [" +
                             number_text(range.min_deg) + ", " + number_text(range.max_deg) + "] deg");
  }
  LoopCommand command;
  command.kind = CommandKind::kSimTrace;
  command.arms = arms.value();
  command.trace = trace.get();
  if (Status s = c.send(command); !s) return s.prefixed("sim trace");
  c.keep_trace(std::move(trace), c.stamp());
  return Status::Ok();
}

Status sim_noise(Context& c, std::span<const std::string_view> args) {
  if (args.size() != 2) return Status::Error("sim noise: expected on or off");
  Result<bool> on = parse_on_off(args[1], "sim noise");
  if (!on.ok()) return on.status();
  LoopCommand command;
  command.kind = CommandKind::kSimNoise;
  command.flag = on.value();
  return c.send(command).prefixed("sim noise");
}

Status sim_trunk(Context& c, std::span<const std::string_view> args) {
  if (c.device_name() != "flexos") return Status::Error("sim trunk: only the Flexos simulator has a trunk IMU");
  if (args.size() != 2) return Status::Error("sim trunk: expected DEG");
  const ProfileParam* limit = c.profile().find("subject.trunk_max_deg");
  const double max_deg = limit ? limit->value : 90.0;
  Result<double> angle = parse_in_range(args[1], "sim trunk", -max_deg, max_deg, "deg");
  if (!angle.ok()) return angle.status();
  LoopCommand command;
  command.kind = CommandKind::kSimTrunk;
  command.a = angle.value();
  return c.send(command).prefixed("sim trunk");
}

Status run_sim(CommandContext& ctx, std::span<const std::string_view> args) {
  Context& c = context_of(ctx);
  if (!c.simulated_hardware())
    return Status::Error("sim: the hardware backend is not the simulator");
  const std::string_view verb = args[0];
  if (verb == "hold") return sim_hold(c, args);
  if (verb == "sine") return sim_sine(c, args);
  if (verb == "trace") return sim_trace(c, args);
  if (verb == "noise") return sim_noise(c, args);
  if (verb == "trunk") return sim_trunk(c, args);
  return Status::Error("sim: expected hold, sine, trace, noise or trunk, got '" + std::string(verb) + "'");
}

std::vector<std::string> complete_sim(CommandContext&, int arg_index, std::span<const std::string_view> args) {
  std::vector<std::string> words;
  if (arg_index == 0) {
    for (std::string_view word : kSimWords) words.emplace_back(word);
  } else if (args[0] == "noise" && arg_index == 1) {
    words = {"on", "off"};
  } else if ((args[0] == "hold" && arg_index == 2) || (args[0] == "sine" && arg_index == 4) ||
             (args[0] == "trace" && arg_index == 2)) {
    for (std::string_view word : kArmWords) words.emplace_back(word);
  }
  return words;
}

}  // namespace

const CommandSpec kSimCommand{
    "sim", "sim hold DEG | sine MEAN_DEG AMP_DEG PERIOD_S | trace FILE [left|right|both] | noise on|off | trunk DEG",
    "make the simulated subject hold, swing, replay a trace, bend (Flexos); switch sensor noise", 2, 5, run_sim,
    complete_sim, {},
    "The arm blends to a new trajectory over subject.transition_s. A trace is a CSV or NDJSON file\n"
    "in the replay format (see README); it plays from the session time and holds its last angle."};

}  // namespace exo
