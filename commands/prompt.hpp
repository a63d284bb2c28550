#pragma once
/// \file
/// The interactive console's prompt text: the device, the commanded mode and the safety
/// supervisor's state, so that the operator sees a latched fault before typing the next
/// command. Not real-time.
#include <string>
#include <string_view>

#include "src/safety/fault.hpp"
#include "src/telemetry/records.hpp"

namespace exo {

class Context;

/// `DEVICE MODE STATE`, e.g. "hpulse off disabled", "flexos fixed enabled"; in state
/// fault "flexos fixed FAULT sensor_nan" (the first latched fault's code) with " +N"
/// when N more are latched.
std::string prompt_text(std::string_view device, Mode mode, const SafetyStatus& safety);

/// The prompt of a session: its device, the mode the console commanded and the loop's
/// latest safety status.
std::string prompt_text(const Context& c);

}  // namespace exo
