#pragma once
/// \file
/// The members of one telemetry NDJSON record that `replay` and `report` read.
/// Lines in the encoder's own compact form take a fast path (a strict scanner for
/// a subset of JSON: objects two deep, plain ASCII strings, numbers, literals); any
/// other line goes through nlohmann::json, so both give the same fields and every
/// invalid line gets nlohmann's diagnosis.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "src/core/arm.hpp"

namespace exo {

/// One member's value, as far as the offline tools care.
struct JsonField {
  /// kOther: an array.
  enum class Kind : uint8_t { kAbsent, kNull, kNumber, kString, kObject, kTrue, kFalse, kOther };
  Kind kind = Kind::kAbsent;
  double number = 0;  ///< when kNumber
  std::string text;   ///< when kString

  bool is(Kind k) const { return kind == k; }
};

/// The per-arm object of a sample ("left" / "right"): the angle (replay), and the
/// level, assistive torques and simulated effort (report).
struct ArmFields {
  JsonField::Kind kind = JsonField::Kind::kAbsent;  ///< kObject when the members below are read
  JsonField theta_deg;
  JsonField theta_dot_dps;
  JsonField level;       ///< H-PULSE: level the spring reached
  JsonField tau_Nm;      ///< H-PULSE: assistive torque of the spring, N·m
  JsonField tau_des_Nm;  ///< Flexos: desired joint torque, N·m
  JsonField tau_j_Nm;    ///< Flexos: measured joint torque, N·m
  JsonField effort_Nm;   ///< simulated shoulder effort, N·m (+ flexor, − extensor; null on hardware)
};

/// Top-level members: `type`, `t`, `event`, `label` (events), `arm`, `level`
/// (windows), the trial and protocol event members (`trial`, `trials`, `subject`,
/// `condition`, `task`, `load_kg`, `seconds`, `state`), the fault members (`tick`,
/// `code`, `sensor`, `value`, `reaction`; `arm`), a sample's `recorder` and the two
/// arm objects; all other members are ignored.
struct RecordFields {
  JsonField type, t, event, label, arm, level;
  JsonField trial, trials, subject, condition, task, load_kg, seconds, state;
  JsonField tick, code, sensor, value, reaction, recorder;
  std::array<ArmFields, kArmCount> arms;

  /// A sample the flight recorder added between two samples of the stream's rate
  /// ("recorder":true): readers that need an even rate skip it.
  bool recorder_sample() const { return recorder.is(JsonField::Kind::kTrue); }
};

/// Parses one line holding one JSON object. On failure returns false and sets *error
/// to "invalid JSON at column N: ...", "number overflow parsing '1e999'" or
/// "not a JSON object". Not real-time.
bool parse_record(std::string_view line, RecordFields* fields, std::string* error);

/// "" when `field` holds a number (always finite: JSON has no NaN or Inf and a
/// number beyond the double range fails to parse), else "NAME is missing",
/// "NAME is null" or "NAME is not a number". Not real-time.
std::string number_problem(const JsonField& field, std::string_view name);

/// The fast path alone: returns false, with *fields undefined, as soon as the line
/// leaves the subset it handles (or is invalid). Not real-time.
bool parse_record_fast(std::string_view line, RecordFields* fields);

/// The same through nlohmann::json only: the reference the fast path agrees with.
bool parse_record_reference(std::string_view line, RecordFields* fields, std::string* error);

}  // namespace exo
