#pragma once
/// \file
/// The provenance record that starts a recording (the first line of a file stream):
/// who wrote it, for which device, with which constants, protocol, seed and subject.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "src/config/profile.hpp"

namespace exo {

/// What the header record says. Empty strings are written as null.
struct RecordingHeader {
  double t_s = 0;                    ///< session time of the stream's first tick, s
  std::string version;               ///< program version
  std::string device;                ///< "hpulse" or "flexos"
  double loop_rate_Hz = 0;           ///< control loop rate, Hz
  double rate_Hz = 0;                ///< this stream's sample rate, Hz
  uint32_t fields = 0;               ///< SampleField mask of this stream's samples
  /// Flight recorder window (TelemetryWriter::set_flight_recorder()) before and after
  /// a fault, s; both 0: off (written as null).
  double recorder_before_s = 0;
  double recorder_after_s = 0;
  const Profile* profile = nullptr;  ///< the full profile in use (null: not recorded)
  std::string profile_sha256;        ///< SHA-256 of the profile file, hex
  /// Calibration values in effect (name, value), in the order given.
  std::vector<std::pair<std::string, double>> calibration;
  std::string protocol_path;         ///< protocol file being run
  std::string protocol_sha256;       ///< its SHA-256, hex
  uint64_t seed = 0;                 ///< seed of the simulator and protocols
  std::string subject;               ///< pseudonymous subject id
  std::string start_wall_time;       ///< wall-clock start, ISO 8601 UTC
};

/// {"type":"header","v":1,"t":..,"program":"exoctl","version":..,"device":..,
///  "loop_rate_Hz":..,"rate_Hz":..,"flight_recorder":{"before_s":..,"after_s":..}|null,
///  "fields":[..],"seed":..,"subject":..,
///  "start_wall_time":..,"profile_path":..,"profile_sha256":..,
///  "profile":{"params":{KEY:VALUE,..},"tables":{KEY:{"x":[..],"y":[..]},..}},
///  "calibration":{NAME:VALUE,..},"protocol_path":..,"protocol_sha256":..}
/// as one line with its '\n'. Not real-time.
std::string encode_header(const RecordingHeader& header);

}  // namespace exo
