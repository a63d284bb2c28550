#include "src/telemetry/recording_header.hpp"

#include <charconv>
#include <string_view>

#include "src/telemetry/ndjson_encoder.hpp"

namespace exo {
namespace {

void key(std::string_view name, std::string* out) {
  out->push_back(',');
  append_json_string(name, out);
  out->push_back(':');
}

void string_or_null(std::string_view value, std::string* out) {
  if (value.empty()) {
    out->append("null");
  } else {
    append_json_string(value, out);
  }
}

void unsigned_integer(uint64_t value, std::string* out) {
  char buffer[24];
  const char* end = std::to_chars(buffer, buffer + sizeof buffer, value).ptr;
  out->append(buffer, static_cast<size_t>(end - buffer));
}

void number_array(const std::vector<double>& values, std::string* out) {
  out->push_back('[');
  for (size_t i = 0; i < values.size(); ++i) {
    if (i > 0) out->push_back(',');
    append_json_number(values[i], out);
  }
  out->push_back(']');
}

void profile_object(const Profile& profile, std::string* out) {
  out->append("{\"params\":{");
  bool first = true;
  for (const auto& [name, param] : profile.params) {
    if (!first) out->push_back(',');
    first = false;
    append_json_string(name, out);
    out->push_back(':');
    append_json_number(param.value, out);
  }
  out->append("},\"tables\":{");
  first = true;
  for (const auto& [name, table] : profile.tables) {
    if (!first) out->push_back(',');
    first = false;
    append_json_string(name, out);
    out->append(":{\"x\":");
    number_array(table.x, out);
    out->append(",\"y\":");
    number_array(table.y, out);
    out->push_back('}');
  }
  out->append("}}");
}

}  // namespace

std::string encode_header(const RecordingHeader& header) {
  std::string out;
  out.reserve(4096);
  out.append("{\"type\":\"header\",\"v\":");
  unsigned_integer(kTelemetrySchemaVersion, &out);
  key("t", &out);
  append_json_number(header.t_s, &out);
  out.append(",\"program\":\"exoctl\"");
  key("version", &out);
  string_or_null(header.version, &out);
  key("device", &out);
  string_or_null(header.device, &out);
  key("loop_rate_Hz", &out);
  append_json_number(header.loop_rate_Hz, &out);
  key("rate_Hz", &out);
  append_json_number(header.rate_Hz, &out);
  key("flight_recorder", &out);
  if (header.recorder_before_s == 0 && header.recorder_after_s == 0) {
    out.append("null");
  } else {
    out.append("{\"before_s\":");
    append_json_number(header.recorder_before_s, &out);
    out.append(",\"after_s\":");
    append_json_number(header.recorder_after_s, &out);
    out.push_back('}');
  }
  key("fields", &out);
  out.push_back('[');
  bool first = true;
  for (uint32_t bit = 1; bit & kEverySampleField; bit <<= 1) {
    if ((header.fields & bit) == 0) continue;
    if (!first) out.push_back(',');
    first = false;
    append_json_string(sample_field_name(bit), &out);
  }
  out.push_back(']');
  key("seed", &out);
  unsigned_integer(header.seed, &out);
  key("subject", &out);
  string_or_null(header.subject, &out);
  key("start_wall_time", &out);
  string_or_null(header.start_wall_time, &out);
  key("profile_path", &out);
  string_or_null(header.profile == nullptr ? std::string_view() : header.profile->source, &out);
  key("profile_sha256", &out);
  string_or_null(header.profile_sha256, &out);
  key("profile", &out);
  if (header.profile == nullptr) {
    out.append("null");
  } else {
    profile_object(*header.profile, &out);
  }
  key("calibration", &out);
  out.push_back('{');
  first = true;
  for (const auto& [name, value] : header.calibration) {
    if (!first) out.push_back(',');
    first = false;
    append_json_string(name, &out);
    out.push_back(':');
    append_json_number(value, &out);
  }
  out.push_back('}');
  key("protocol_path", &out);
  string_or_null(header.protocol_path, &out);
  key("protocol_sha256", &out);
  string_or_null(header.protocol_sha256, &out);
  out.append("}\n");
  return out;
}

}  // namespace exo
