#pragma once
/// \file
/// Figure 5: a whole protocol run end to end — the built `exoctl` running H-PULSE
/// Session #1 in --fast with its recording written to a file. Timed from outside, as a
/// user would run it.
#include <cstdint>
#include <string>
#include <vector>

namespace exo::bench {

struct ProtocolRun {
  double wall_s = 0;          ///< spawn to exit
  double cpu_s = 0;           ///< user + system CPU of the child
  double simulated_s = 0;     ///< session time the recording reached (its last `t`), s
  uint64_t file_bytes = 0;    ///< size of the recording
  uint64_t records = 0;       ///< lines of the recording
  std::string error;          ///< why it failed ("" when it ran and exited 0)
};

/// Runs `exoctl ARGS... --record PATH` with stdin from /dev/null and stdout/stderr
/// discarded, then reads the recording's size, line count and last time stamp and
/// removes it. Not real-time.
ProtocolRun time_protocol_run(const std::string& exoctl, const std::vector<std::string>& args,
                              const std::string& record_path);

/// `exoctl` beside this benchmark's executable ("" when it is not there).
std::string exoctl_beside_self();

}  // namespace exo::bench
