#include "src/model/arm_model.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <numbers>
#include <string_view>

#include "src/core/number_text.hpp"
#include "src/core/value_checks.hpp"

namespace exo {
namespace {

/// Version written as `v` in arm_torque records.
constexpr int kArmTorqueRecordVersion = 1;

Status must_be_fraction(const char* key, double value) {
  if (value > 0 && value <= 1) return Status::Ok();
  return Status::Error(std::string(key) + ": must be in (0, 1] (got " + number_text(value) + ")");
}

/// sin of an angle in degrees, reduced to [0, 90] deg before converting to radians
/// so that 0, 90, 180 and 270 deg give exactly 0, 1, 0 and -1.
double sin_deg(double angle_deg) noexcept {
  // remainder(x, 360) is x itself for |x| <= 180: skip the division there.
  double reduced_deg = std::fabs(angle_deg) <= 180.0 ? angle_deg : std::remainder(angle_deg, 360.0);  // [-180, 180]
  const double sign = reduced_deg < 0 ? -1.0 : 1.0;
  reduced_deg = std::fabs(reduced_deg);
  if (reduced_deg > 90.0) reduced_deg = 180.0 - reduced_deg;
  return sign * std::sin(reduced_deg * std::numbers::pi / 180.0);
}

/// 100·part/whole, %; 0 when whole is exactly 0.
double percent_of(double part, double whole) noexcept {
  return whole == 0 ? 0.0 : 100.0 * part / whole;
}

/// Two decimals; the buffer holds any finite double (DBL_MAX has 309 integer digits).
std::string fixed2(double value) {
  char text[320];
  const auto [end, ec] = std::to_chars(text, text + sizeof text, value, std::chars_format::fixed, 2);
  return ec == std::errc() ? std::string(text, end) : std::string("?");
}

void append_number(double value, std::string* out) {
  if (!std::isfinite(value)) {
    out->append("null");
    return;
  }
  char text[32];
  const char* end = std::to_chars(text, text + sizeof text, value).ptr;
  out->append(text, static_cast<size_t>(end - text));
}

void append_member(std::string_view key, double value, std::string* out) {
  out->append(",\"").append(key).append("\":");
  append_number(value, out);
}

}  // namespace

Status ArmModelConfig::validate() const {
  const struct {
    const char* key;
    double value;
  } fractions[] = {
      {"arm.upper_mass_fraction", arm_mass_fraction},
      {"arm.forearm_mass_fraction", forearm_mass_fraction},
      {"arm.hand_mass_fraction", hand_mass_fraction},
      {"arm.upper_length_fraction", arm_length_fraction},
      {"arm.forearm_length_fraction", forearm_length_fraction},
      {"arm.hand_length_fraction", hand_length_fraction},
      {"arm.upper_com_fraction", arm_com_fraction},
      {"arm.forearm_com_fraction", forearm_com_fraction},
      {"arm.hand_com_fraction", hand_com_fraction},
      {"arm.load_mass_fraction", load_mass_fraction},
  };
  for (const auto& fraction : fractions) {
    if (Status status = must_be_fraction(fraction.key, fraction.value); !status.ok()) return status;
  }
  return must_be_positive("arm.gravity_m_per_s2", gravity_m_per_s2);
}

Status Anthropometry::validate() const {
  if (Status status = must_be_positive("mass_kg", mass_kg); !status.ok()) return status;
  return must_be_positive("height_m", height_m);
}

double shoulder_gravity_torque_Nm(const ArmModelConfig& config, const Anthropometry& anthro,
                                  double shoulder_deg, double elbow_deg, double load_kg) noexcept {
  const double upper_m = config.arm_length_fraction * anthro.height_m;
  const double forearm_m = config.forearm_length_fraction * anthro.height_m;
  const double hand_m = config.hand_length_fraction * anthro.height_m;
  const double upper_sin = sin_deg(shoulder_deg);
  const double forearm_sin = elbow_deg == 0 ? upper_sin : sin_deg(shoulder_deg + elbow_deg);

  const double elbow_x_m = upper_m * upper_sin;
  const double upper_com_x_m = config.arm_com_fraction * elbow_x_m;
  const double forearm_com_x_m = elbow_x_m + config.forearm_com_fraction * forearm_m * forearm_sin;
  const double hand_com_x_m = elbow_x_m + (forearm_m + config.hand_com_fraction * hand_m) * forearm_sin;

  const double moment_kg_m = config.arm_mass_fraction * anthro.mass_kg * upper_com_x_m +
                             config.forearm_mass_fraction * anthro.mass_kg * forearm_com_x_m +
                             (config.hand_mass_fraction * anthro.mass_kg + load_kg) * hand_com_x_m;
  return config.gravity_m_per_s2 * moment_kg_m;
}

double shoulder_inertia_kg_m2(const ArmModelConfig& config, const Anthropometry& anthro, double elbow_deg,
                              double load_kg) noexcept {
  const double upper_m = config.arm_length_fraction * anthro.height_m;
  const double forearm_m = config.forearm_length_fraction * anthro.height_m;
  const double hand_m = config.hand_length_fraction * anthro.height_m;
  const double upper_kg = config.arm_mass_fraction * anthro.mass_kg;
  const double forearm_kg = config.forearm_mass_fraction * anthro.mass_kg;
  const double hand_kg = config.hand_mass_fraction * anthro.mass_kg;
  // Squared distance from the shoulder of a point `along_m` down the forearm's line
  // (from the elbow), the forearm flexed by elbow_deg from the upper arm's line.
  const double elbow_cos = sin_deg(90.0 - elbow_deg);
  const auto squared_distance_m2 = [&](double along_m) {
    return upper_m * upper_m + along_m * along_m + 2.0 * upper_m * along_m * elbow_cos;
  };
  constexpr double kRodAboutCentre = 1.0 / 12.0;  // thin uniform rod: m·L²/12
  const double upper_com_m = config.arm_com_fraction * upper_m;
  const double upper_kg_m2 = upper_kg * (kRodAboutCentre * upper_m * upper_m + upper_com_m * upper_com_m);
  const double forearm_kg_m2 =
      forearm_kg * (kRodAboutCentre * forearm_m * forearm_m +
                    squared_distance_m2(config.forearm_com_fraction * forearm_m));
  const double hand_kg_m2 =
      (hand_kg + load_kg) * squared_distance_m2(forearm_m + config.hand_com_fraction * hand_m);
  return upper_kg_m2 + forearm_kg_m2 + hand_kg_m2;
}

ArmTorqueReport arm_torque_report(const ArmModelConfig& config, const Anthropometry& anthro,
                                  double shoulder_deg, double elbow_deg, double load_kg,
                                  double assist_Nm) noexcept {
  ArmTorqueReport report;
  report.load_kg = load_kg < 0 ? config.load_mass_fraction * anthro.mass_kg : load_kg;
  report.bio_Nm = shoulder_gravity_torque_Nm(config, anthro, shoulder_deg, elbow_deg, 0.0);
  report.bio_load_Nm = shoulder_gravity_torque_Nm(config, anthro, shoulder_deg, elbow_deg, report.load_kg);
  report.assist_Nm = assist_Nm;
  report.assist_pct_of_bio = percent_of(assist_Nm, report.bio_Nm);
  report.assist_pct_of_bio_load = percent_of(assist_Nm, report.bio_load_Nm);
  return report;
}

std::string format_arm_torque_report(const ArmTorqueReport& report) {
  constexpr std::string_view kTorqueHeading = "torque_Nm";
  constexpr std::string_view kPercentHeading = "assist_pct";
  const std::array<std::array<std::string, 3>, 3> rows = {{
      {"arm", fixed2(report.bio_Nm), fixed2(report.assist_pct_of_bio)},
      {"arm + " + fixed2(report.load_kg) + " kg load", fixed2(report.bio_load_Nm),
       fixed2(report.assist_pct_of_bio_load)},
      {"assistance", fixed2(report.assist_Nm), ""},
  }};
  size_t label_width = 0;
  size_t torque_width = kTorqueHeading.size();
  size_t percent_width = kPercentHeading.size();
  for (const auto& row : rows) {
    label_width = std::max(label_width, row[0].size());
    torque_width = std::max(torque_width, row[1].size());
    percent_width = std::max(percent_width, row[2].size());
  }
  const auto line = [&](std::string_view label, std::string_view torque, std::string_view percent) {
    std::string text(label);
    text.append(label_width - label.size() + 2 + torque_width - torque.size(), ' ').append(torque);
    if (!percent.empty()) text.append(2 + percent_width - percent.size(), ' ').append(percent);
    return text.append("\n");
  };
  std::string out = line("", kTorqueHeading, kPercentHeading);
  for (const auto& row : rows) out += line(row[0], row[1], row[2]);
  return out;
}

std::string arm_torque_report_json(const ArmTorqueReport& report) {
  std::string out = "{\"type\":\"arm_torque\",\"v\":" + std::to_string(kArmTorqueRecordVersion);
  append_member("bio_Nm", report.bio_Nm, &out);
  append_member("bio_load_Nm", report.bio_load_Nm, &out);
  append_member("load_kg", report.load_kg, &out);
  append_member("assist_Nm", report.assist_Nm, &out);
  append_member("assist_pct_bio", report.assist_pct_of_bio, &out);
  append_member("assist_pct_bio_load", report.assist_pct_of_bio_load, &out);
  out.append("}");
  return out;
}

}  // namespace exo
