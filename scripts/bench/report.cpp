#include <algorithm>
#include <nlohmann/json.hpp>

#include "scripts/bench/encoder_bench.hpp"
#include "scripts/bench/format.hpp"
#include "scripts/bench/results.hpp"

namespace exo::bench {
namespace {

/// A goal on a figure: on its median, or (`worst`) on its largest value over the
/// repetitions, for counts that must be zero in every run.
struct Goal {
  enum class Compare { kAtLeast, kAtMost, kBelow };
  std::string text;  ///< as printed
  double bound;
  Compare compare;
  bool worst = false;
  bool met(double value) const {
    switch (compare) {
      case Compare::kAtLeast: return value >= bound;
      case Compare::kAtMost: return value <= bound;
      case Compare::kBelow: return value < bound;
    }
    return false;
  }
  std::string met_when() const {
    const char* op = compare == Compare::kAtLeast ? " >= " : (compare == Compare::kAtMost ? " <= " : " < ");
    return std::string(worst ? "max" : "median") + op + significant(bound, 2);
  }
};

/// The figures with goals (performance.md), by quantity name.
const std::vector<std::pair<std::string, Goal>>& goals() {
  using C = Goal::Compare;
  static const std::vector<std::pair<std::string, Goal>> table = {
      {"loop_vs_cyclictest.p50_ratio", {"<= 1.1", 1.1, C::kAtMost}},
      {"loop_vs_cyclictest.p99_ratio", {"<= 1.1", 1.1, C::kAtMost}},
      {"telemetry_isolation.p99_ratio", {"<= 1.1", 1.1, C::kAtMost}},
      {"telemetry_isolation.drops_keeping_up", {"0", 0, C::kAtMost, true}},
      {"telemetry_isolation.drops_unaccounted", {"0", 0, C::kAtMost, true}},
      {"loop_allocations", {"0", 0, C::kAtMost, true}},
      {"loop_minor_faults", {"0", 0, C::kAtMost, true}},
      {"fast_vs_kernel.hpulse", {">= 0.5", 0.5, C::kAtLeast}},
      {"fast_vs_kernel.flexos", {">= 0.5", 0.5, C::kAtLeast}},
      {"fast_telemetry_vs_off", {">= 0.3", 0.3, C::kAtLeast}},
      {"fast_telemetry_vs_off.flexos", {">= 0.3", 0.3, C::kAtLeast}},
      {"encoder_vs_nlohmann", {">= 3", 3, C::kAtLeast}},
      {"command_latency_ticks.p999", {"<= 1 tick", 1, C::kAtMost, true}},
      {"replay_hour_s", {"well under 1 s", 1, C::kBelow}},
      {"replay_hour_csv_s", {"well under 1 s", 1, C::kBelow}},
      {"protocol_session1_s", {"< 60 s", 60, C::kBelow}},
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

/// The value a goal judges: the median, or the largest for a `worst` goal.
double judged(const Goal& goal, const Quantity& quantity) {
  return goal.worst ? quantity.series.max() : quantity.series.median();
}

std::string met_text(const Results& results, const std::string& name) {
  const Goal* goal = goal_of(name);
  const Quantity* quantity = find(results, name);
  if (goal == nullptr) return "-";
  if (quantity == nullptr || !quantity->measured()) return "not measured";
  return goal->met(judged(*goal, *quantity)) ? "met" : "missed";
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

/// How the real-time figures (1, 2, 3, 6) were taken.
std::string rt_text(const Results& results) {
  if (results.rt_runs == 0) return "not measured (--no-rt)";
  const auto size = [&](const char* key) {
    const auto it = results.sizes.find(key);
    return std::to_string(it == results.sizes.end() ? 0 : it->second);
  };
  return std::to_string(results.rt_runs) + " repetition" + (results.rt_runs == 1 ? "" : "s") +
         ", the cores swapped each time: the Flexos loop (SCHED_FIFO, 1 kHz) beside cyclictest on the other\n"
         "          core for " + size("rt_seconds_per_run") + " s, both started together at the same priority; then the loop alone " +
         size("telemetry_seconds_per_run") + " s each with telemetry off,\n"
         "          to a pipe read by a reader that keeps up, and by one that stalls " + size("telemetry_stall_ms") +
         " ms (ring " + size("telemetry_ring_records") + " records), in a rotated order";
}

}  // namespace

void print_table(const Results& results, std::ostream& out) {
  const auto q = [&](const char* name) { return find(results, name); };
  const auto row = [&](const std::string& figure, const std::string& reference, const std::string& measured,
                       const std::string& ratio, const std::string& goal_name) -> std::vector<std::string> {
    return {figure, reference, measured, ratio, goal_name.empty() ? "-" : goal_text(goal_name),
            goal_name.empty() ? "-" : met_text(results, goal_name)};
  };
  const auto us = [&](const char* name) { return spread_text(q(name), 1, "us"); };
  const auto count = [&](const char* name) { return spread_text(q(name), 1, ""); };
  const auto ratio = [&](const char* name) { return spread_text(q(name), 1, ""); };
  const std::string encoder_figure =
      "5 NDJSON encoder, sample record (" + std::to_string(sample_record_values()) + " values)";
  std::vector<std::vector<std::string>> rows = {
      {"figure", "reference (same run)", "measured", "ratio", "goal", "met?"},
      row("1 real-time loop (Flexos + simulator, SCHED_FIFO, 1 kHz): wake-up p50", "cyclictest " + us("rt.cyclictest_p50_us"),
          us("rt.loop_p50_us"), ratio("loop_vs_cyclictest.p50_ratio"), "loop_vs_cyclictest.p50_ratio"),
      row("1 wake-up p99", "cyclictest " + us("rt.cyclictest_p99_us"), us("rt.loop_p99_us"),
          ratio("loop_vs_cyclictest.p99_ratio"), "loop_vs_cyclictest.p99_ratio"),
      row("1 wake-up p99.9", "cyclictest " + us("rt.cyclictest_p999_us"), us("rt.loop_p999_us"),
          ratio("loop_vs_cyclictest.p999_ratio"), ""),
      row("1 wake-up max", "cyclictest " + us("rt.cyclictest_max_us"), us("rt.loop_max_us"),
          ratio("loop_vs_cyclictest.max_ratio"), ""),
      row("1 wake-ups a period or more late", "cyclictest " + count("rt.cyclictest_late_wakeups"),
          count("rt.loop_late_wakeups"), ratio("loop_vs_cyclictest.overrun_ratio") + " (add-one)", ""),
      row("2 loop with 1 kHz NDJSON to a pipe, reader keeps up: wake-up p99", "telemetry off " + us("telemetry.off_p99_us"),
          us("telemetry.pipe_p99_us"), ratio("telemetry_isolation.p99_ratio"), "telemetry_isolation.p99_ratio"),
      row("2 records dropped, reader keeps up", "-", count("telemetry_isolation.drops_keeping_up"), "-",
          "telemetry_isolation.drops_keeping_up"),
      row("2 reader stalls: wake-up p99", "telemetry off", us("telemetry.stalled_p99_us"),
          ratio("telemetry_isolation.stalled_p99_ratio"), ""),
      row("2 reader stalls: records dropped (missing - reported)", "-",
          count("telemetry_isolation.drops_stalled") + " (" + count("telemetry_isolation.drops_unaccounted") + ")", "-",
          "telemetry_isolation.drops_unaccounted"),
      row("3 heap allocations on the loop thread after start", "-", count("loop_allocations"), "-", "loop_allocations"),
      row("3 minor page faults on the loop thread after warm-up", "-", count("loop_minor_faults"), "-", "loop_minor_faults"),
      row("4 control step: HpulseDevice::update + SimHal read/write", "kernel " + spread_text(q("kernel_ns_per_step"), 1, "ns"),
          spread_text(q("device_step_ns"), 1, "ns"), ratio("control_step_vs_kernel"), ""),
      row("4 fast-mode loop (simulated clock), H-PULSE, telemetry off", "kernel " + rate_spread(q("kernel_steps_per_s"), "steps"),
          rate_spread(q("loop_steps_per_s"), "steps"), ratio("fast_vs_kernel.hpulse"), "fast_vs_kernel.hpulse"),
      row("4 fast-mode loop, Flexos, telemetry off", "kernel " + rate_spread(q("flexos_kernel_steps_per_s"), "steps"),
          rate_spread(q("flexos_loop_steps_per_s"), "steps"), ratio("fast_vs_kernel.flexos"), "fast_vs_kernel.flexos"),
      row("4 fast-mode H-PULSE, 1 kHz sample stream to a file", "the loop, telemetry off",
          rate_spread(q("loop_telemetry_steps_per_s"), "steps"), ratio("fast_telemetry_vs_off"), "fast_telemetry_vs_off"),
      row("4 fast-mode Flexos, 1 kHz sample stream to a file", "the loop, telemetry off",
          rate_spread(q("flexos_loop_telemetry_steps_per_s"), "steps"), ratio("fast_telemetry_vs_off.flexos"),
          "fast_telemetry_vs_off.flexos"),
      row(encoder_figure, "nlohmann build+dump " + rate_spread(q("nlohmann_records_per_s"), "rec"),
          rate_spread(q("encoder_records_per_s"), "rec"), ratio("encoder_vs_nlohmann"), "encoder_vs_nlohmann"),
      row("6 command latency, queued to applied: p50", "-", spread_text(q("command_latency_ticks.p50"), 1, "ticks"), "-", ""),
      row("6 command latency p99.9", "-", spread_text(q("command_latency_ticks.p999"), 1, "ticks"), "-",
          "command_latency_ticks.p999"),
      row("6 command latency max", "-", spread_text(q("command_latency_ticks.max"), 1, "ticks"), "-", ""),
      row("7 replay 1 h, 100 Hz, 2 arms: replay_trace in memory", "-", spread_text(q("replay_hour_s"), 1, "s"), "-",
          "replay_hour_s"),
      row("7 replay 1 h from CSV: run_replay end to end", "-", spread_text(q("replay_hour_csv_s"), 1, "s"), "-",
          "replay_hour_csv_s"),
      row("8 H-PULSE Session #1 protocol, --fast, recorded at 100 Hz", "simulated time",
          spread_text(q("protocol_session1_s"), 1, "s"), spread_text(q("protocol_session1_speedup"), 1, "x real time"),
          "protocol_session1_s"),
  };

  out << "exoctl_bench " << results.date << "\n"
      << "machine:  " << results.machine.nproc << " processors, " << results.machine.cpu << ", "
      << results.machine.kernel << "\n"
      << "build:    " << results.build << "\n"
      << "load:     " << results.load_start << " before, " << results.load_end << " after (1, 5, 15 min)\n"
      << "profile:  " << results.profile_source << "\n"
      << "commands: " << join(results.commands, " ; ") << "\n"
      << "runs:     " << results.runs << " interleaved repetition" << (results.runs == 1 ? "" : "s") << (results.quick ? " (--quick)" : "")
      << "; each takes every measurement once, in this order: H-PULSE kernel, device step, fill,\n"
      << "          loop off, empty loop, loop with telemetry, update, sim; Flexos kernel, device step, fill, loop off,\n"
      << "          loop with telemetry, update, sim; encoder, nlohmann, nlohmann dump-only, file sink, replay, replay from\n"
      << "          CSV; then (without --quick) one run of the H-PULSE Session #1 protocol\n"
      << "real time: " << rt_text(results) << "\n"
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
  const auto worst = [&](const std::string& name) -> json {
    const Quantity* quantity = find(results, name);
    return quantity != nullptr && quantity->measured() ? json(quantity->series.max()) : json(nullptr);
  };
  json j;
  j["machine"] = {{"nproc", results.machine.nproc}, {"cpu", results.machine.cpu}, {"kernel", results.machine.kernel}};
  j["date"] = results.date;
  j["build"] = results.build;
  j["load_average"] = {{"before", results.load_start}, {"after", results.load_end}};
  j["commands"] = results.commands;
  j["runs"] = results.runs;
  j["rt_runs"] = results.rt_runs;
  j["quick"] = results.quick;
  j["profile"] = results.profile_source;
  // The keys of the issue, each the median over the repetitions, except counts that
  // must be zero in every run (allocations, faults, drops, latency maxima): their largest.
  j["loop_vs_cyclictest"] = {{"p50_ratio", value("loop_vs_cyclictest.p50_ratio")},
                             {"p99_ratio", value("loop_vs_cyclictest.p99_ratio")},
                             {"p999_ratio", value("loop_vs_cyclictest.p999_ratio")},
                             {"max_ratio", value("loop_vs_cyclictest.max_ratio")},
                             {"overrun_ratio", value("loop_vs_cyclictest.overrun_ratio")}};
  j["telemetry_isolation"] = {{"p99_ratio", value("telemetry_isolation.p99_ratio")},
                              {"stalled_p99_ratio", value("telemetry_isolation.stalled_p99_ratio")},
                              {"drops_keeping_up", worst("telemetry_isolation.drops_keeping_up")},
                              {"drops_stalled", value("telemetry_isolation.drops_stalled")},
                              {"drops_unaccounted", worst("telemetry_isolation.drops_unaccounted")}};
  j["loop_allocations"] = worst("loop_allocations");
  j["loop_minor_faults"] = worst("loop_minor_faults");
  j["control_step_vs_kernel"] = value("control_step_vs_kernel");
  j["fast_vs_kernel"] = {{"hpulse", value("fast_vs_kernel.hpulse")}, {"flexos", value("fast_vs_kernel.flexos")}};
  j["fast_telemetry_vs_off"] = value("fast_telemetry_vs_off");
  j["fast_telemetry_vs_off_flexos"] = value("fast_telemetry_vs_off.flexos");
  j["encoder_vs_nlohmann"] = value("encoder_vs_nlohmann");
  j["command_latency_ticks"] = {{"p50", value("command_latency_ticks.p50")},
                                {"p999", worst("command_latency_ticks.p999")},
                                {"max", worst("command_latency_ticks.max")}};
  j["replay_hour_s"] = value("replay_hour_s");
  j["replay_hour_csv_s"] = value("replay_hour_csv_s");
  j["protocol_session1_s"] = value("protocol_session1_s");
  json goal_objects = json::object();
  for (const auto& [name, goal] : goals()) {
    const Quantity* quantity = find(results, name);
    const bool measured = quantity != nullptr && quantity->measured();
    goal_objects[name] = {{"goal", goal.text},
                          {"met_when", goal.met_when()},
                          {"value", goal.worst ? worst(name) : value(name)},
                          {"met", measured ? json(goal.met(judged(goal, *quantity))) : json(nullptr)}};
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
