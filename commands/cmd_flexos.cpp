// calibrate imu, ff: the Flexos active device (enable and disable: cmd_safety.cpp).
#include <cstring>

#include "commands/arg_parse.hpp"
#include "commands/builtin_commands.hpp"
#include "commands/context.hpp"

namespace exo {
namespace {

constexpr std::string_view kCalibrateWords[] = {"imu"};
constexpr std::string_view kOnOffWords[] = {"on", "off"};

std::string result_text(const FlexosStatus& status) {
  return std::string(status.calibration_result.data(),
                     strnlen(status.calibration_result.data(), status.calibration_result.size()));
}

Status run_calibrate(CommandContext& ctx, std::span<const std::string_view> args) {
  Context& c = context_of(ctx);
  if (args[0] != "imu") return Status::Error("calibrate: expected 'imu', got '" + std::string(args[0]) + "'");
  const ProfileParam* default_seconds = c.profile().find("calibration.seconds");
  double seconds = default_seconds->value;
  if (args.size() == 3 && args[1] == "--seconds") {
    Result<double> given = parse_in_range(args[2], "calibrate imu --seconds", default_seconds->min,
                                          default_seconds->max, "s");
    if (!given.ok()) return given.status();
    seconds = given.value();
  } else if (args.size() != 1) {
    return Status::Error("calibrate: usage: calibrate imu [--seconds S]");
  }
  // The loop disables the motors when a fault latches: ask it, not only what was commanded.
  if (c.device_enabled()) return Status::Error("calibrate imu: refused while the motors are enabled ('disable' first)");
  const uint32_t before = c.loop().status().sample.flexos.calibrations;
  LoopCommand command;
  command.kind = CommandKind::kCalibrateImu;
  command.value = seconds;
  if (Status s = c.send(command); !s) return s.prefixed("calibrate imu");
  // The subject stands still for the averaging time; the result is there one tick later.
  if (Status s = c.wait(seconds + 2.0 / c.rate_Hz()); !s) return s.prefixed("calibrate imu");
  FlexosStatus status = c.loop().status().sample.flexos;
  while (status.calibrations == before && c.loop().running()) {
    c.loop().wait_completed(c.loop().completed() + 1);
    status = c.loop().status().sample.flexos;
  }
  if (result_text(status) != "ok") return Status::Error("calibrate imu: refused: " + result_text(status));
  c.out() << "calibration ok: trunk offset " << number_text(status.trunk_offset_deg) << " deg, left arm zero "
          << number_text(status.arm_offset_deg[0]) << " deg, right arm zero " << number_text(status.arm_offset_deg[1])
          << " deg\n";
  return Status::Ok();
}

Status run_ff(CommandContext& ctx, std::span<const std::string_view> args) {
  Result<bool> on = parse_on_off(args[0], "ff");
  if (!on.ok()) return on.status();
  LoopCommand command;
  command.kind = CommandKind::kFeedForward;
  command.flag = on.value();
  return context_of(ctx).send(command).prefixed("ff");
}

}  // namespace

const CommandSpec kCalibrateCommand{
    "calibrate", "calibrate imu [--seconds S]",
    "average the IMUs while the subject stands still, upright, arms down", 1, 3, run_calibrate, nullptr,
    kCalibrateWords,
    "The back IMU's inclination becomes the trunk offset and each arm IMU's reading its zero.\n"
    "Refused while the motors are enabled, while the subject moves, or when an offset is beyond\n"
    "its plausibility bound (calibration.*); a refused calibration keeps the previous one."};
const CommandSpec kFeedForwardCommand{"ff", "ff on|off", "switch the velocity feed-forward of the torque reference",
                                      1, 1, run_ff, nullptr, kOnOffWords};

}  // namespace exo
