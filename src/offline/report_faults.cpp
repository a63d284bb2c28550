#include "src/offline/report_faults.hpp"

#include <cmath>
#include <cstdio>

#include "src/offline/report_tables.hpp"

namespace exo {
namespace {

using Kind = JsonField::Kind;
using Json = nlohmann::ordered_json;

const std::vector<std::string> kFaultHeader = {"t_s", "code", "sensor", "arm", "reaction"};

std::string text_or_empty(const JsonField& field) {
  return field.is(Kind::kString) ? field.text : std::string();
}

std::string cell(const std::string& text) { return text.empty() ? "-" : text; }

Json string_or_null(const std::string& text) { return text.empty() ? Json(nullptr) : Json(text); }

std::string three_decimals(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3f", value);
  return text;
}

}  // namespace

std::optional<FaultRow> fault_row(const RecordFields& fields, std::string* problem) {
  *problem = number_problem(fields.t, "fault 't'");
  if (!problem->empty()) return std::nullopt;
  if (!fields.code.is(Kind::kString)) {
    *problem = "fault 'code' is not a string";
    return std::nullopt;
  }
  FaultRow row;
  row.t_s = fields.t.number;
  if (fields.tick.is(Kind::kNumber) && fields.tick.number >= 0 &&
      fields.tick.number == std::floor(fields.tick.number)) {
    row.tick = static_cast<uint64_t>(fields.tick.number);
  }
  row.code = fields.code.text;
  row.sensor = text_or_empty(fields.sensor);
  row.arm = text_or_empty(fields.arm);
  if (fields.value.is(Kind::kNumber)) row.value = fields.value.number;
  row.reaction = text_or_empty(fields.reaction);
  return row;
}

std::string format_fault_table(const std::vector<FaultRow>& rows) {
  std::vector<std::vector<std::string>> lines = {kFaultHeader};
  for (const FaultRow& r : rows) {
    lines.push_back({three_decimals(r.t_s), r.code, cell(r.sensor), cell(r.arm), cell(r.reaction)});
  }
  return "faults latched by the safety supervisor: " + std::to_string(rows.size()) + "\n" +
         aligned_table(lines, kFaultHeader.size());
}

Json fault_rows_json(const std::vector<FaultRow>& rows) {
  Json list = Json::array();
  for (const FaultRow& r : rows) {
    list.push_back({{"t", r.t_s},
                    {"tick", r.tick ? Json(*r.tick) : Json(nullptr)},
                    {"code", r.code},
                    {"sensor", string_or_null(r.sensor)},
                    {"arm", string_or_null(r.arm)},
                    {"value", r.value ? Json(*r.value) : Json(nullptr)},
                    {"reaction", string_or_null(r.reaction)}});
  }
  return list;
}

}  // namespace exo
