#pragma once
/// \file
/// Everything one benchmark run measured, and how it prints: a table with notes, or
/// one JSON object.
#include <cstdint>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "scripts/bench/bench_stats.hpp"
#include "scripts/bench/machine.hpp"

namespace exo::bench {

/// One measured quantity: a value per repetition.
struct Quantity {
  std::string unit;
  Series series;
  std::string error;  ///< why the figure was aborted ("" when measured)
  bool measured() const { return error.empty() && !series.empty(); }
};

struct Results {
  Machine machine;
  std::string date;
  std::string build;  ///< build_description()
  std::string load_start, load_end;  ///< load averages before and after the measurements
  std::vector<std::string> commands;
  int runs = 0;     ///< repetitions of the fast-mode, encoder and replay figures
  int rt_runs = 0;  ///< repetitions of the real-time figures (0: not measured, --no-rt)
  bool quick = false;
  std::string profile_source;
  std::string temp_dir, temp_fs;  ///< where the temporary files went, and its file system
  /// Work per timed measurement, by quantity name (steps, records, ...).
  std::map<std::string, uint64_t> sizes;
  /// Raw quantities and per-repetition ratios, by name (see bench_main.cpp).
  std::map<std::string, Quantity> q;
  std::vector<std::string> notes;
};

void print_table(const Results& results, std::ostream& out);
void print_json(const Results& results, std::ostream& out);

}  // namespace exo::bench
