#include "commands/prompt.hpp"

#include "commands/context.hpp"

namespace exo {

std::string prompt_text(std::string_view device, Mode mode, const SafetyStatus& safety) {
  std::string text = std::string(device) + " " + mode_name(mode) + " ";
  if (safety.state != SafetyState::kFault) return text + std::string(safety_state_name(safety.state));
  text += "FAULT";
  if (safety.fault_count > 0) text += " " + std::string(fault_code_name(safety.faults[0].code));
  if (safety.fault_count > 1) text += " +" + std::to_string(safety.fault_count - 1);
  return text;
}

std::string prompt_text(const Context& c) { return prompt_text(c.device_name(), c.mode, c.loop().status().safety); }

}  // namespace exo
