// status [--json]: what the loop reports now.
#include <cinttypes>
#include <cstdio>
#include <string>

#include "commands/arg_parse.hpp"
#include "commands/builtin_commands.hpp"
#include "commands/context.hpp"
#include "src/model/arm_model_profile.hpp"
#include "src/telemetry/ndjson_encoder.hpp"

namespace exo {
namespace {

constexpr std::string_view kStatusWords[] = {"--json"};

std::string level_text(int level) { return level < 0 ? "unknown" : std::to_string(level); }

/// Assistance as a percentage of the subject's arm gravity torque at the arm's present
/// angle (elbow taken as straight: the exoskeleton does not measure it); 0 when the
/// arm torque is ~0 (arm down).
double assist_percent(const Context& c, const ArmSample& a) {
  Result<ArmModelConfig> config = arm_model_config_from_profile(c.profile());
  Result<Anthropometry> anthro = anthropometry_from_profile(c.profile());
  if (!config.ok() || !anthro.ok()) return 0.0;
  const ArmTorqueReport report = arm_torque_report(config.value(), anthro.value(), a.q_deg, 0.0, 0.0, a.tau_des_Nm);
  return report.assist_pct_of_bio;
}

void print_flexos_arms(Context& c, const LoopStatus& s) {
  std::ostream& out = c.out();
  char line[256];
  out << "arm      q_deg  omega_dps  phi_deg  tau_des_Nm  tau_j_Nm  tau_m_Nm  current_A  inhibited  enabled  "
         "assist_pct\n";
  for (Arm arm : kArms) {
    const ArmSample& a = s.sample.arm[static_cast<size_t>(index(arm))];
    std::snprintf(line, sizeof line, "%-8s %5.1f  %9.1f  %7.2f  %10.3f  %8.3f  %8.3f  %9.3f  %9s  %7s  %10.1f\n",
                  std::string(arm_name(arm)).c_str(), a.q_deg, a.omega_dps, a.phi_deg, a.tau_des_Nm, a.tau_j_Nm,
                  a.tau_m_Nm, a.current_A, a.inhibited ? "yes" : "no", a.enabled ? "yes" : "no",
                  assist_percent(c, a));
    out << line;
  }
  const FlexosStatus& f = s.sample.flexos;
  std::snprintf(line, sizeof line,
                "assist   tau_max_g %.3f N·m   feed-forward %s   calibration %s (trunk %.2f, left %.2f, right %.2f deg)\n",
                f.tau_max_g_Nm, f.feed_forward ? "on" : "off",
                f.calibrating ? "running" : (f.calibrated ? "valid" : "none"), f.trunk_offset_deg, f.arm_offset_deg[0],
                f.arm_offset_deg[1]);
  out << line;
}

std::string fault_arm_name(const FaultRecord& fault) {
  return fault.arm == 0 || fault.arm == 1 ? std::string(arm_name(static_cast<Arm>(fault.arm))) : "-";
}

/// The supervisor: its state, each latched fault, homing (H-PULSE), the counters.
void print_safety(Context& c, const SafetyStatus& safety) {
  std::ostream& out = c.out();
  char line[256];
  std::snprintf(line, sizeof line, "state    %s   faults latched since start %" PRIu64 "   clamp cycles %" PRIu64 "\n",
                std::string(safety_state_name(safety.state)).c_str(), safety.faults_total, safety.clamp_cycles);
  out << line;
  for (int i = 0; i < safety.fault_count && i < kMaxLatchedFaults; ++i) {
    const FaultRecord& f = safety.faults[static_cast<size_t>(i)];
    std::snprintf(line, sizeof line, "fault    %-19s  sensor %-7s  arm %-5s  t %.3f s  value %s  reaction %s\n",
                  std::string(fault_code_name(f.code)).c_str(), std::string(fault_source_name(f.source)).c_str(),
                  fault_arm_name(f).c_str(), f.t_s, number_text(f.value).c_str(),
                  std::string(reaction_name(f.reaction)).c_str());
    out << line;
  }
  if (c.device_name() == "hpulse")
    out << "homing   required: left " << (safety.homing_required[0] ? "yes" : "no") << ", right "
        << (safety.homing_required[1] ? "yes" : "no") << "\n";
}

void print_text(Context& c, const LoopStatus& s) {
  std::ostream& out = c.out();
  char line[256];
  std::snprintf(line, sizeof line, "device   %s (%s)   mode %s   t %.3f s   tick %" PRIu64 "\n",
                c.device_name().c_str(), c.simulated_hardware() ? "simulated" : "hardware",
                mode_name(s.sample.mode), s.sample.t_s, s.sample.tick);
  out << line;
  print_safety(c, s.safety);
  if (c.device_name() == "flexos") {
    print_flexos_arms(c, s);
  } else {
    out << "arm      theta_deg  theta_dot_dps  level_cmd  level  spring_mm  tau_Nm\n";
    for (Arm arm : kArms) {
      const ArmSample& a = s.sample.arm[static_cast<size_t>(index(arm))];
      std::snprintf(line, sizeof line, "%-8s %9.2f  %13.1f  %9d  %5s  %9.3f  %6.3f\n",
                    std::string(arm_name(arm)).c_str(), a.theta_deg, a.theta_dot_dps, a.level_cmd,
                    level_text(a.level).c_str(), a.spring_mm, a.tau_Nm);
      out << line;
    }
  }
  std::snprintf(line, sizeof line, "loop     %g Hz %s; %s\n", c.rate_Hz(),
                c.fast() ? "simulated clock (--fast)" : "real time", describe(c.loop().rt_grant()).c_str());
  out << line;
  std::snprintf(line, sizeof line,
                "timing   overruns %" PRIu64 "   late commands %" PRIu64 "   wake-up p50 %.1f us  p99 %.1f us  max %.1f us\n",
                s.overruns, s.late_commands, s.wake_p50_ns / 1e3, s.wake_p99_ns / 1e3, s.wake_max_ns / 1e3);
  out << line;
  std::snprintf(line, sizeof line,
                "commands applied %" PRIu64 "   queued-to-applied p50 %" PRIu64 "  p99.9 %" PRIu64 "  max %" PRIu64 " ticks\n",
                s.commands_applied, s.command_latency_p50_ticks, s.command_latency_p999_ticks, s.command_latency_max_ticks);
  out << line;
  std::snprintf(line, sizeof line, "hygiene  loop allocations %s   loop minor faults %ld (after warm-up)\n",
                s.loop_allocations < 0 ? "not counted in this build" : std::to_string(s.loop_allocations).c_str(),
                s.loop_minor_faults);
  out << line;
  const std::vector<StreamInfo> streams = c.writer().list();
  std::snprintf(line, sizeof line, "telemetry  %zu stream(s)   ring drops %" PRIu64 "\n", streams.size(),
                s.records_dropped);
  out << line;
  for (const StreamInfo& stream : streams) {
    out << "  #" << stream.id << " " << stream.sink << "  " << number_text(stream.rate_Hz) << " Hz  records "
        << stream.records_written << "  dropped " << stream.samples_dropped;
    if (stream.failed) out << "  FAILED: " << stream.message;
    else if (stream.stopped) out << "  stopped";
    out << "\n";
  }
}

void append_safety_json(const Context& c, const SafetyStatus& safety, std::string* text) {
  *text += ",\"state\":\"" + std::string(safety_state_name(safety.state)) + "\",\"faults\":[";
  for (int i = 0; i < safety.fault_count && i < kMaxLatchedFaults; ++i) {
    const FaultRecord& f = safety.faults[static_cast<size_t>(i)];
    *text += i == 0 ? "{\"code\":\"" : ",{\"code\":\"";
    *text += std::string(fault_code_name(f.code)) + "\",\"sensor\":\"" + std::string(fault_source_name(f.source)) +
             "\",\"arm\":";
    *text += f.arm == 0 || f.arm == 1 ? "\"" + fault_arm_name(f) + "\"" : std::string("null");
    *text += ",\"t\":";
    append_json_number(f.t_s, text);
    *text += ",\"value\":";
    append_json_number(f.value, text);
    *text += ",\"reaction\":\"" + std::string(reaction_name(f.reaction)) + "\"}";
  }
  *text += "],\"faults_total\":" + std::to_string(safety.faults_total);
  *text += ",\"clamp_cycles\":" + std::to_string(safety.clamp_cycles);
  if (c.device_name() == "hpulse")
    *text += std::string(",\"homing_required\":{\"left\":") + (safety.homing_required[0] ? "true" : "false") +
             ",\"right\":" + (safety.homing_required[1] ? "true" : "false") + "}";
}

void print_json(Context& c, const LoopStatus& s) {
  std::string text = "{\"type\":\"status\",\"v\":1,\"device\":";
  append_json_string(c.device_name(), &text);
  text += ",\"mode\":\"";
  text += mode_name(s.sample.mode);
  text += "\",\"t\":";
  append_json_number(s.sample.t_s, &text);
  text += ",\"tick\":" + std::to_string(s.sample.tick);
  append_safety_json(c, s.safety, &text);
  const bool flexos = c.device_name() == "flexos";
  for (Arm arm : kArms) {
    const ArmSample& a = s.sample.arm[static_cast<size_t>(index(arm))];
    if (flexos) {
      text += ",\"" + std::string(arm_name(arm)) + "\":{";
      const std::pair<const char*, double> fields[] = {
          {"q_deg", a.q_deg},       {"omega_dps", a.omega_dps}, {"phi_deg", a.phi_deg},
          {"tau_des_Nm", a.tau_des_Nm}, {"tau_j_Nm", a.tau_j_Nm}, {"tau_m_Nm", a.tau_m_Nm},
          {"current_A", a.current_A}, {"gamma_rad", a.gamma_rad}, {"assist_pct", assist_percent(c, a)}};
      for (const auto& [name, value] : fields) {
        text += "\"" + std::string(name) + "\":";
        append_json_number(value, &text);
        text += ",";
      }
      text += "\"level_cmd\":" + std::to_string(a.level_cmd);
      text += std::string(",\"inhibited\":") + (a.inhibited ? "true" : "false");
      text += std::string(",\"enabled\":") + (a.enabled ? "true" : "false") + "}";
      continue;
    }
    text += ",\"" + std::string(arm_name(arm)) + "\":{\"theta_deg\":";
    append_json_number(a.theta_deg, &text);
    text += ",\"theta_dot_dps\":";
    append_json_number(a.theta_dot_dps, &text);
    text += ",\"level_cmd\":" + std::to_string(a.level_cmd) + ",\"level\":";
    text += a.level < 0 ? "null" : std::to_string(a.level);
    text += ",\"spring_mm\":";
    append_json_number(a.spring_mm, &text);
    text += ",\"tau_Nm\":";
    append_json_number(a.tau_Nm, &text);
    text += "}";
  }
  if (flexos) {
    const FlexosStatus& f = s.sample.flexos;
    text += ",\"tau_max_g_Nm\":";
    append_json_number(f.tau_max_g_Nm, &text);
    text += std::string(",\"feed_forward\":") + (f.feed_forward ? "true" : "false");
    text += std::string(",\"calibrated\":") + (f.calibrated ? "true" : "false");
    text += ",\"trunk_offset_deg\":";
    append_json_number(f.trunk_offset_deg, &text);
    text += ",\"left_offset_deg\":";
    append_json_number(f.arm_offset_deg[0], &text);
    text += ",\"right_offset_deg\":";
    append_json_number(f.arm_offset_deg[1], &text);
  }
  const RtGrant& grant = c.loop().rt_grant();
  text += ",\"clock\":\"" + std::string(c.fast() ? "simulated" : "real") + "\"";
  text += ",\"sched_fifo\":" + std::string(grant.sched_fifo ? "true" : "false");
  text += ",\"mlockall\":" + std::string(grant.mlockall ? "true" : "false");
  text += ",\"timer_slack_1ns\":" + std::string(grant.timer_slack_1ns ? "true" : "false");
  text += ",\"cpu\":" + (grant.cpu < 0 ? std::string("null") : std::to_string(grant.cpu));
  text += ",\"overruns\":" + std::to_string(s.overruns);
  text += ",\"late_commands\":" + std::to_string(s.late_commands);
  text += ",\"ring_drops\":" + std::to_string(s.records_dropped);
  text += ",\"commands_applied\":" + std::to_string(s.commands_applied);
  text += ",\"command_latency_ticks\":{\"p50\":" + std::to_string(s.command_latency_p50_ticks) +
          ",\"p999\":" + std::to_string(s.command_latency_p999_ticks) +
          ",\"max\":" + std::to_string(s.command_latency_max_ticks) + "}";
  text += ",\"loop_allocations\":" + (s.loop_allocations < 0 ? std::string("null") : std::to_string(s.loop_allocations));
  text += ",\"loop_minor_faults\":" + std::to_string(s.loop_minor_faults);
  text += ",\"wake_p50_us\":";
  append_json_number(s.wake_p50_ns / 1e3, &text);
  text += ",\"wake_p99_us\":";
  append_json_number(s.wake_p99_ns / 1e3, &text);
  text += ",\"wake_max_us\":";
  append_json_number(s.wake_max_ns / 1e3, &text);
  text += ",\"streams\":" + std::to_string(c.writer().list().size()) + "}\n";
  c.out() << text;
}

Status run_status(CommandContext& ctx, std::span<const std::string_view> args) {
  Context& c = context_of(ctx);
  if (!args.empty() && args[0] != "--json")
    return Status::Error("status: unknown option '" + std::string(args[0]) + "' (only --json)");
  const LoopStatus s = c.loop().status();
  if (args.empty()) print_text(c, s);
  else print_json(c, s);
  return Status::Ok();
}

}  // namespace

const CommandSpec kStatusCommand{"status", "status [--json]",
                                 "show mode, safety state and latched faults, per-arm angle, levels, spring position, "
                                 "torque, loop timing and streams",
                                 0, 1, run_status, nullptr, kStatusWords};

}  // namespace exo
