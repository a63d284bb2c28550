#include <algorithm>
#include <nlohmann/json.hpp>

#include "scripts/bench/encoder_bench.hpp"
#include "scripts/bench/format.hpp"
#include "scripts/bench/results.hpp"

namespace exo::bench {
namespace {

/// A goal on a figure's median.
struct Goal {
  std::string text;  ///< as printed
  double bound;
  bool at_least;     ///< median >= bound (else median < bound)
  bool met(double value) const { return at_least ? value >= bound : value < bound; }
};

/// The figures with goals (performance.md), by quantity name.
const std::vector<std::pair<std::string, Goal>>& goals() {
  static const std::vector<std::pair<std::string, Goal>> table = {
      {"fast_vs_kernel.hpulse", {">= 0.5", 0.5, true}},
      {"fast_telemetry_vs_off", {">= 0.3", 0.3, true}},
      {"encoder_vs_nlohmann", {">= 3", 3, true}},
      {"replay_hour_s", {"well under 1 s", 1, false}},
      {"replay_hour_csv_s", {"well under 1 s", 1, false}},
      {"protocol_session1_s", {"< 60 s", 60, false}},
  };
  return table;
}

const Goal* goal_of(const std::string& name) {
  for (const auto& [key, goal] : goals())
    if (key == name) return &goal;
  return nullptr;
}

const Quantity* find(const Results& results, const std::string& name) {
  const auto it = results.q.find(name);
  return it == results.q.end() ? nullptr : &it->second;
}

/// "median [min..max] unit", the values divided by `scale`, or "aborted".
std::string spread_text(const Quantity* quantity, double scale, const std::string& unit) {
  if (quantity == nullptr || !quantity->measured()) return "aborted";
  const Series& s = quantity->series;
  return significant(s.median() / scale) + " [" + significant(s.min() / scale) + ".." +
         significant(s.max() / scale) + "]" + (unit.empty() ? "" : " " + unit);
}

/// A rate quantity with the prefix its median suits: "4.85 [4.51..7.62] M steps/s".
std::string rate_spread(const Quantity* quantity, const std::string& what) {
  std::string prefix;
  const double scale = rate_scale(quantity != nullptr ? quantity->series.median() : 0, &prefix);
  return spread_text(quantity, scale, prefix + what + "/s");
}

std::string goal_text(const std::string& name) {
  const Goal* goal = goal_of(name);
  return goal == nullptr ? "-" : goal->text;
}

std::string met_text(const Results& results, const std::string& name) {
  const Goal* goal = goal_of(name);
  const Quantity* quantity = find(results, name);
  if (goal == nullptr) return "-";
  if (quantity == nullptr || !quantity->measured()) return "not measured";
  return goal->met(quantity->series.median()) ? "met" : "missed";
}

std::string join(const std::vector<std::string>& parts, const std::string& separator) {
  std::string text;
  for (const std::string& part : parts) text += (text.empty() ? "" : separator) + part;
  return text;
}

std::string work_text(const Results& results) {
  const auto count = [&](const char* key) {
    const auto it = results.sizes.find(key);
    return significant(it == results.sizes.end() ? 0.0 : static_cast<double>(it->second), 2);
  };
  return "kernel " + count("kernel_steps") + " steps, device step " + count("device_steps") +
         " steps, loop " + count("loop_ticks") + " ticks (telemetry off) and " + count("loop_telemetry_ticks") +
         " ticks (on), empty loop " + count("empty_loop_ticks") + " ticks, parts " + count("part_steps") +
         " steps each, encoder " + count("encoder_records") + " records, nlohmann " + count("nlohmann_records") + " records, replay 1 h (" + count("replay_samples") +
         " samples per arm)";
}

}  // namespace

void print_table(const Results& results, std::ostream& out) {
  const auto q = [&](const char* name) { return find(results, name); };
  const std::string encoder_figure =
      "3 NDJSON encoder, sample record (" + std::to_string(sample_record_values()) + " values)";
  std::vector<std::vector<std::string>> rows = {
      {"figure", "reference (same run)", "measured", "ratio", "goal", "met?"},
      {"1 control step: HpulseDevice::update + SimHal read/write", "kernel " + spread_text(q("kernel_ns_per_step"), 1, "ns"),
       spread_text(q("device_step_ns"), 1, "ns"), spread_text(q("control_step_vs_kernel"), 1, ""), "-", "-"},
      {"2 fast-mode loop (simulated clock), telemetry off", "kernel " + rate_spread(q("kernel_steps_per_s"), "steps"),
       rate_spread(q("loop_steps_per_s"), "steps"), spread_text(q("fast_vs_kernel.hpulse"), 1, ""), goal_text("fast_vs_kernel.hpulse"),
       met_text(results, "fast_vs_kernel.hpulse")},
      {"2 fast-mode loop, 1 kHz sample stream to a file", "the loop, telemetry off",
       rate_spread(q("loop_telemetry_steps_per_s"), "steps"), spread_text(q("fast_telemetry_vs_off"), 1, ""),
       goal_text("fast_telemetry_vs_off"), met_text(results, "fast_telemetry_vs_off")},
      {encoder_figure, "nlohmann build+dump " + rate_spread(q("nlohmann_records_per_s"), "rec"),
       rate_spread(q("encoder_records_per_s"), "rec"), spread_text(q("encoder_vs_nlohmann"), 1, ""), goal_text("encoder_vs_nlohmann"),
       met_text(results, "encoder_vs_nlohmann")},
      {"4 replay 1 h, 100 Hz, 2 arms: replay_trace in memory", "-", spread_text(q("replay_hour_s"), 1, "s"), "-",
       goal_text("replay_hour_s"), met_text(results, "replay_hour_s")},
      {"4 replay 1 h from CSV: run_replay end to end", "-", spread_text(q("replay_hour_csv_s"), 1, "s"), "-",
       goal_text("replay_hour_csv_s"), met_text(results, "replay_hour_csv_s")},
      {"5 H-PULSE Session #1 protocol, --fast, recorded at 100 Hz", "simulated time",
       spread_text(q("protocol_session1_s"), 1, "s"), spread_text(q("protocol_session1_speedup"), 1, "x real time"),
       goal_text("protocol_session1_s"), met_text(results, "protocol_session1_s")},
  };

  out << "exoctl_bench " << results.date << "\n"
      << "machine:  " << results.machine.nproc << " processors, " << results.machine.cpu << ", "
      << results.machine.kernel << "\n"
      << "build:    " << results.build << "\n"
      << "load:     " << results.load_start << " before, " << results.load_end << " after (1, 5, 15 min)\n"
      << "profile:  " << results.profile_source << "\n"
      << "commands: " << join(results.commands, " ; ") << "\n"
      << "runs:     " << results.runs << " interleaved repetition" << (results.runs == 1 ? "" : "s") << (results.quick ? " (--quick)" : "")
      << "; each takes every measurement once, in this order: kernel, device step, fill, loop off,\n"
      << "          empty loop, loop with telemetry, update, sim, encoder, nlohmann, nlohmann dump-only, file sink, replay,\n"
      << "          replay from CSV; then (without --quick) one run of the H-PULSE Session #1 protocol\n"
      << "work:     " << work_text(results) << " per measurement\n\n";

  std::vector<size_t> widths(rows.front().size(), 0);
  for (const auto& row : rows)
    for (size_t c = 0; c < row.size(); ++c) widths[c] = std::max(widths[c], row[c].size());
  for (size_t r = 0; r < rows.size(); ++r) {
    std::string line;
    for (size_t c = 0; c < rows[r].size(); ++c) {
      line += rows[r][c];
      if (c + 1 < rows[r].size()) line += std::string(widths[c] - rows[r][c].size() + 2, ' ');
    }
    out << line << "\n";
    if (r == 0) {
      size_t total = 0;
      for (size_t w : widths) total += w + 2;
      out << std::string(total - 2, '-') << "\n";
    }
  }
  out << "\nmedian [min..max] over the repetitions; a ratio is the median of the per-repetition ratios of\n"
         "speeds (measured / reference, higher is faster), each from measurements taken side by side;\n"
         "'well under 1 s' counts as met when the median is below 1 s.\n";
  out << "\nnotes:\n";
  for (const std::string& note : results.notes) out << "- " << note << "\n";
  for (const auto& [name, quantity] : results.q)
    if (!quantity.error.empty()) out << "- " << name << " aborted: " << quantity.error << "\n";
}

void print_json(const Results& results, std::ostream& out) {
  using json = nlohmann::ordered_json;
  const auto value = [&](const std::string& name) -> json {
    const Quantity* quantity = find(results, name);
    return quantity != nullptr && quantity->measured() ? json(quantity->series.median()) : json(nullptr);
  };
  json j;
  j["machine"] = {{"nproc", results.machine.nproc}, {"cpu", results.machine.cpu}, {"kernel", results.machine.kernel}};
  j["date"] = results.date;
  j["build"] = results.build;
  j["load_average"] = {{"before", results.load_start}, {"after", results.load_end}};
  j["commands"] = results.commands;
  j["runs"] = results.runs;
  j["quick"] = results.quick;
  j["profile"] = results.profile_source;
  j["control_step_vs_kernel"] = value("control_step_vs_kernel");
  j["fast_vs_kernel"] = {{"hpulse", value("fast_vs_kernel.hpulse")}};
  j["fast_telemetry_vs_off"] = value("fast_telemetry_vs_off");
  j["encoder_vs_nlohmann"] = value("encoder_vs_nlohmann");
  j["replay_hour_s"] = value("replay_hour_s");
  j["replay_hour_csv_s"] = value("replay_hour_csv_s");
  j["protocol_session1_s"] = value("protocol_session1_s");
  json goal_objects = json::object();
  for (const auto& [name, goal] : goals()) {
    const Quantity* quantity = find(results, name);
    const bool measured = quantity != nullptr && quantity->measured();
    goal_objects[name] = {{"goal", goal.text},
                          {"met_when", std::string(goal.at_least ? "median >= " : "median < ") + significant(goal.bound, 2)},
                          {"median", value(name)},
                          {"met", measured ? json(goal.met(quantity->series.median())) : json(nullptr)}};
  }
  j["goals"] = goal_objects;
  json raw = json::object();
  for (const auto& [name, quantity] : results.q) {
    json entry = {{"unit", quantity.unit}};
    if (quantity.measured()) {
      entry["median"] = quantity.series.median();
      entry["min"] = quantity.series.min();
      entry["max"] = quantity.series.max();
      entry["values"] = quantity.series.values();
    } else {
      entry["median"] = nullptr;
      entry["error"] = quantity.error.empty() ? "not measured" : quantity.error;
    }
    raw[name] = entry;
  }
  j["raw"] = raw;
  j["work"] = results.sizes;
  j["notes"] = results.notes;
  out << j.dump(2) << "\n";
}

}  // namespace exo::bench
