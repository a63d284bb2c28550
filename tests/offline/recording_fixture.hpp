#pragma once
// Hand-written NDJSON recordings in the telemetry wire format: trial events, window
// records and H-PULSE / Flexos samples with the simulated effort.
#include <cstdio>
#include <string>

namespace exo::test {

/// One trial's event members.
struct FixtureTrial {
  int index = 1;
  int count = 1;
  std::string subject = "S01";
  std::string condition = "EXO-Adaptive";
  std::string task = "A";
  double load_kg = 0;
};

/// A number as the encoder writes it (shortest round trip is not needed here).
inline std::string num(double value) {
  char text[40];
  std::snprintf(text, sizeof text, "%.10g", value);
  return text;
}

/// `{"type":"event",...,"event":"trial_start"|"trial_end",...}` and '\n'.
inline std::string trial_event(const char* event, const FixtureTrial& trial, double t_s) {
  return R"({"type":"event","v":1,"t":)" + num(t_s) + R"(,"event":")" + event +
         R"(","trial":)" + std::to_string(trial.index) + R"(,"trials":)" +
         std::to_string(trial.count) + R"(,"subject":")" + trial.subject +
         R"(","condition":")" + trial.condition + R"(","task":")" + trial.task +
         R"(","load_kg":)" + num(trial.load_kg) + R"(,"seconds":120})" + "\n";
}

/// A window record of `arm` closing at t_s with `level`, and '\n'.
inline std::string window_record(const char* arm, double t_s, int level) {
  return R"({"type":"window","arm":")" + std::string(arm) + R"(","k":0,"t":)" + num(t_s) +
         R"(,"x_stat":6,"w_stat":1,"x_dyn":0,"w_dyn":0,"A":)" + std::to_string(level) +
         R"(,"level":)" + std::to_string(level) + "}\n";
}

/// An H-PULSE sample, both arms alike: spring level, torque and effort, and '\n'.
inline std::string hpulse_sample(double t_s, int level, double tau_Nm, double effort_Nm) {
  const std::string arm = R"({"theta_deg":90,"theta_dot_dps":0,"level_cmd":0,"level":)" +
                          std::to_string(level) + R"(,"spring_mm":0,"tau_Nm":)" + num(tau_Nm) +
                          R"(,"effort_Nm":)" + num(effort_Nm) + R"(,"load_kg":0})";
  return R"({"type":"sample","v":1,"t":)" + num(t_s) + R"(,"seq":0,"mode":"adaptive","left":)" +
         arm + R"(,"right":)" + arm + "}\n";
}

/// A Flexos sample, both arms alike: desired and measured joint torque and effort.
inline std::string flexos_sample(double t_s, double tau_des_Nm, double tau_j_Nm,
                                 double effort_Nm) {
  const std::string arm = R"({"level_cmd":6,"q_deg":90,"tau_des_Nm":)" + num(tau_des_Nm) +
                          R"(,"tau_j_Nm":)" + num(tau_j_Nm) + R"(,"effort_Nm":)" +
                          num(effort_Nm) + R"(,"load_kg":0,"inhibited":false,"enabled":true})";
  return R"({"type":"sample","v":1,"t":)" + num(t_s) + R"(,"seq":0,"mode":"adaptive","left":)" +
         arm + R"(,"right":)" + arm + "}\n";
}

}  // namespace exo::test
