#pragma once
/// \file
/// The faults section of `report`: the faults the safety supervisor latched during a
/// recording ("type":"fault" records), in file order.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "src/offline/ndjson_record.hpp"

namespace exo {

/// One latched fault.
struct FaultRow {
  double t_s = 0;                ///< session time it latched, s
  std::optional<uint64_t> tick;  ///< its control tick (absent when the record lacks it)
  std::string code;              ///< fault code ("sensor_nan", ...)
  std::string sensor;            ///< sensor or channel ("angle", ...; "" when absent)
  std::string arm;               ///< "left", "right", or "" (not an arm's fault)
  std::optional<double> value;   ///< the offending value (absent: null or not given)
  std::string reaction;          ///< "sto", "ss1", "hold" ("" when absent)
};

/// The fault a "fault" record holds, or nullopt with *problem set when `t` is not a
/// number or `code` not a string; the other members are taken when they have their
/// type and ignored otherwise. Not real-time.
std::optional<FaultRow> fault_row(const RecordFields& fields, std::string* problem);

/// A title line with the count, then aligned columns t_s (three decimals), code,
/// sensor, arm and reaction ("-" where absent), one fault per line.
std::string format_fault_table(const std::vector<FaultRow>& rows);

/// [{"t":..,"tick":..,"code":..,"sensor":..,"arm":..,"value":..,"reaction":..},..],
/// null where a member is absent.
nlohmann::ordered_json fault_rows_json(const std::vector<FaultRow>& rows);

}  // namespace exo
