// level and mode: what the device does.
#include <cmath>

#include "commands/arg_parse.hpp"
#include "commands/builtin_commands.hpp"
#include "commands/context.hpp"

namespace exo {
namespace {

constexpr std::string_view kModeWords[] = {"off", "fixed", "adaptive", "transparent"};
constexpr std::string_view kArmWords[] = {"left", "right", "both"};

/// H-PULSE: fixed and adaptive levels need known spindle positions (empty: they are known).
std::string homing_refusal(Context& c, const char* what) {
  if (c.device_name() != "hpulse") return {};
  const std::string arms = arms_needing_home(c.loop().status().safety);
  if (arms.empty()) return {};
  return std::string(what) + ": refused: spindle position unknown (" + arms + "); run 'home' first";
}

Status run_level(CommandContext& ctx, std::span<const std::string_view> args) {
  Context& c = context_of(ctx);
  const int level_min = static_cast<int>(c.profile().value("algo.level_min"));
  const int level_max = static_cast<int>(c.profile().value("algo.level_max"));
  Result<int> level = parse_whole(args[0], "level", level_min, level_max);
  if (!level.ok()) return level.status();
  Result<ArmMask> arms = parse_arms(args.size() > 1 ? std::optional(args[1]) : std::nullopt);
  if (!arms.ok()) return arms.status().prefixed("level");
  if (c.mode != Mode::kFixed)
    return Status::Error(std::string("level: the mode is ") + mode_name(c.mode) +
                         "; a fixed level needs 'mode fixed' first");
  if (std::string refusal = homing_refusal(c, "level"); !refusal.empty()) return Status::Error(refusal);
  LoopCommand command;
  command.kind = CommandKind::kSetLevel;
  command.level = level.value();
  command.arms = arms.value();
  return c.send(command).prefixed("level");
}

std::vector<std::string> complete_level(CommandContext& ctx, int arg_index, std::span<const std::string_view>) {
  std::vector<std::string> words;
  if (arg_index == 0) {
    const Profile& profile = context_of(ctx).profile();
    for (int level = static_cast<int>(profile.value("algo.level_min"));
         level <= static_cast<int>(profile.value("algo.level_max")); ++level)
      words.push_back(std::to_string(level));
  } else {
    for (std::string_view word : kArmWords) words.emplace_back(word);
  }
  return words;
}

Status run_mode(CommandContext& ctx, std::span<const std::string_view> args) {
  Context& c = context_of(ctx);
  Mode mode;
  if (args[0] == "off") mode = Mode::kOff;
  else if (args[0] == "fixed") mode = Mode::kFixed;
  else if (args[0] == "adaptive") mode = Mode::kAdaptive;
  else if (args[0] == "transparent" && c.device_name() == "flexos") mode = Mode::kTransparent;
  else if (c.device_name() == "flexos")
    return Status::Error("mode: expected off, transparent, fixed or adaptive, got '" + std::string(args[0]) + "'");
  else return Status::Error("mode: expected off, fixed or adaptive, got '" + std::string(args[0]) + "'");
  if (mode == Mode::kFixed || mode == Mode::kAdaptive)
    if (std::string refusal = homing_refusal(c, "mode"); !refusal.empty()) return Status::Error(refusal);
  LoopCommand command;
  command.kind = CommandKind::kSetMode;
  command.mode = mode;
  if (Status sent = c.send(command); !sent) return sent.prefixed("mode");
  c.mode = mode;
  return Status::Ok();
}

}  // namespace

const CommandSpec kLevelCommand{
    "level", "level N [left|right|both]", "set the fixed assistance level of one arm or both", 1, 2, run_level,
    complete_level, {},
    "Needs 'mode fixed'. The spindle moves the springs to the level's pre-tension at its own\n"
    "speed (about 5 s per level) while enabled; 'status' shows the level reached and the spring\n"
    "position. H-PULSE: refused while a spindle position is unknown ('home' first)."};
const CommandSpec kModeCommand{
    "mode", "mode off|fixed|adaptive|transparent", "no assistance, a fixed level, or the adaptive algorithm's level",
    1, 1, run_mode, nullptr, kModeWords,
    "off: H-PULSE: the spindle stays where it is (the algorithm still reports its windows);\n"
    "     Flexos: no torque.\n"
    "fixed: each arm keeps its commanded level ('level N'; Flexos: also 'set gravity.tau_max_g_Nm').\n"
    "adaptive: after each window the algorithm's level is commanded, per arm (Flexos: ramped).\n"
    "transparent (Flexos): zero desired torque, the motor follows the arm.\n"
    "Assistance needs 'enable'. H-PULSE: fixed and adaptive are refused while a spindle position\n"
    "is unknown ('home' first)."};

}  // namespace exo
