#include "src/offline/report_tables.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
#include <string_view>

#include "src/offline/quantile.hpp"

namespace exo {
namespace {

/// The task library's names in the order the tables list them.
constexpr std::array<std::string_view, 13> kTaskOrder = {
    "A",        "B",        "C",       "D",     "E",    "F",   "rom",
    "isometric", "dynamic", "carrying", "bending", "stand", "rest"};

/// Rank of each name: a known task's position, else after them by first appearance.
class Order {
 public:
  explicit Order(std::vector<std::string_view> first) {
    for (std::string_view name : first) add(name);
  }
  void add(std::string_view name) {
    if (std::find(names_.begin(), names_.end(), name) == names_.end()) names_.emplace_back(name);
  }
  size_t rank(std::string_view name) const {
    return static_cast<size_t>(std::find(names_.begin(), names_.end(), name) - names_.begin());
  }

 private:
  std::vector<std::string> names_;
};

Order task_order(const std::vector<TrialArmStats>& trials) {
  Order order({kTaskOrder.begin(), kTaskOrder.end()});
  for (const TrialArmStats& t : trials) order.add(t.trial.task);
  return order;
}

Order condition_order(const std::vector<TrialArmStats>& trials,
                      const std::optional<std::string>& baseline) {
  Order order(baseline ? std::vector<std::string_view>{*baseline} : std::vector<std::string_view>{});
  for (const TrialArmStats& t : trials) order.add(t.trial.condition);
  return order;
}

/// Sorts rows by (condition rank, task rank, arm), stable.
template <class Row>
void sort_rows(std::vector<Row>* rows, const Order& conditions, const Order& tasks) {
  std::stable_sort(rows->begin(), rows->end(), [&](const Row& a, const Row& b) {
    const auto key = [&](const Row& r) {
      return std::array<size_t, 3>{conditions.rank(r.condition), tasks.rank(r.task),
                                   static_cast<size_t>(index(r.arm))};
    };
    return key(a) < key(b);
  });
}

/// Running mean of the values present.
struct Mean {
  double sum = 0;
  size_t n = 0;
  void add(const std::optional<double>& v) {
    if (!v) return;
    sum += *v;
    ++n;
  }
  std::optional<double> value() const {
    if (n == 0) return std::nullopt;
    return sum / static_cast<double>(n);
  }
};

/// Index of the row of (condition, task, arm) in `rows`, appended when new.
template <class Row>
Row& row_of(std::vector<Row>* rows, const TrialArmStats& t) {
  for (Row& r : *rows) {
    if (r.condition == t.trial.condition && r.task == t.trial.task && r.arm == t.arm) return r;
  }
  rows->push_back({});
  Row& r = rows->back();
  r.condition = t.trial.condition;
  r.task = t.trial.task;
  r.arm = t.arm;
  return r;
}

size_t display_width(std::string_view text) {
  return static_cast<size_t>(std::count_if(text.begin(), text.end(), [](char c) {
    return (static_cast<unsigned char>(c) & 0xC0) != 0x80;
  }));
}

std::string printable(std::string_view text) {
  std::string out(text);
  for (char& c : out) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7F) c = '?';
  }
  return out;
}

}  // namespace

std::vector<LevelRow> level_rows(const std::vector<TrialArmStats>& trials) {
  struct Group {
    std::string task;
    Arm arm;
    std::vector<double> medians;
    bool window = false, sample = false;
  };
  std::vector<Group> groups;
  for (const TrialArmStats& t : trials) {
    if (!t.level_median) continue;
    auto found = std::find_if(groups.begin(), groups.end(), [&](const Group& g) {
      return g.task == t.trial.task && g.arm == t.arm;
    });
    if (found == groups.end()) found = groups.insert(groups.end(), Group{t.trial.task, t.arm, {}});
    found->medians.push_back(*t.level_median);
    (t.level_source == LevelSource::kWindow ? found->window : found->sample) = true;
  }
  const Order tasks = task_order(trials);
  std::stable_sort(groups.begin(), groups.end(), [&](const Group& a, const Group& b) {
    return std::pair(tasks.rank(a.task), index(a.arm)) < std::pair(tasks.rank(b.task), index(b.arm));
  });
  std::vector<LevelRow> rows;
  for (const Group& g : groups) {
    const Quartiles q = quartiles(g.medians);
    rows.push_back({g.task, g.arm, g.medians.size(), q.median, q.q1, q.q3, q.q3 - q.q1,
                    g.window && g.sample ? "mixed" : g.window ? "window" : "sample"});
  }
  return rows;
}

std::vector<EffortRow> effort_rows(const std::vector<TrialArmStats>& trials,
                                   const std::optional<std::string>& baseline) {
  struct Sums {
    Mean flexor, extensor, flexor_change, extensor_change;
  };
  std::vector<EffortRow> rows;
  std::vector<Sums> sums;
  for (const TrialArmStats& t : trials) {
    if (!t.flexor_rms_Nm) continue;
    const size_t before = rows.size();
    EffortRow& row = row_of(&rows, t);
    if (rows.size() != before) sums.emplace_back();
    Sums& s = sums[static_cast<size_t>(&row - rows.data())];
    ++row.trials;
    row.baseline = t.baseline;
    s.flexor.add(t.flexor_rms_Nm);
    s.extensor.add(t.extensor_rms_Nm);
    s.flexor_change.add(t.flexor_change_pct);
    s.extensor_change.add(t.extensor_change_pct);
  }
  for (size_t i = 0; i < rows.size(); ++i) {
    rows[i].flexor_rms_Nm = sums[i].flexor.value().value_or(0);
    rows[i].extensor_rms_Nm = sums[i].extensor.value().value_or(0);
    rows[i].paired = sums[i].flexor_change.n;
    rows[i].flexor_change_pct = sums[i].flexor_change.value();
    rows[i].extensor_change_pct = sums[i].extensor_change.value();
  }
  sort_rows(&rows, condition_order(trials, baseline), task_order(trials));
  return rows;
}

std::vector<AssistRow> assist_rows(const std::vector<TrialArmStats>& trials,
                                   const std::optional<std::string>& baseline) {
  struct Sums {
    Mean assist, delay;
  };
  std::vector<AssistRow> rows;
  std::vector<Sums> sums;
  for (const TrialArmStats& t : trials) {
    if (!t.assist_pct && !t.delay_ms) continue;
    const size_t before = rows.size();
    AssistRow& row = row_of(&rows, t);
    if (rows.size() != before) sums.emplace_back();
    Sums& s = sums[static_cast<size_t>(&row - rows.data())];
    ++row.trials;
    s.assist.add(t.assist_pct);
    s.delay.add(t.delay_ms);
  }
  for (size_t i = 0; i < rows.size(); ++i) {
    rows[i].assist_pct = sums[i].assist.value();
    rows[i].assist_trials = sums[i].assist.n;
    rows[i].delay_ms = sums[i].delay.value();
    rows[i].delay_trials = sums[i].delay.n;
  }
  sort_rows(&rows, condition_order(trials, baseline), task_order(trials));
  return rows;
}

std::string aligned_table(const std::vector<std::vector<std::string>>& lines,
                          size_t first_number_column) {
  std::vector<size_t> widths;
  for (const auto& line : lines) {
    if (widths.size() < line.size()) widths.resize(line.size(), 0);
    for (size_t c = 0; c < line.size(); ++c) {
      widths[c] = std::max(widths[c], display_width(printable(line[c])));
    }
  }
  std::string text;
  for (const auto& line : lines) {
    std::string out;
    for (size_t c = 0; c < line.size(); ++c) {
      if (c > 0) out += "  ";
      const std::string cell = printable(line[c]);
      const std::string padding(widths[c] - std::min(widths[c], display_width(cell)), ' ');
      out += c >= first_number_column ? padding + cell : cell + padding;
    }
    out.erase(out.find_last_not_of(' ') + 1);
    text += out + '\n';
  }
  return text;
}

std::string two_decimals(std::optional<double> value) {
  if (!value) return "-";
  char text[32];
  std::snprintf(text, sizeof text, "%.2f", *value);
  // A value that rounds to zero prints as 0.00, whatever its sign.
  if (std::string_view(text) == "-0.00") return "0.00";
  return text;
}

}  // namespace exo
