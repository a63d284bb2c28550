#include "src/offline/ndjson_trace.hpp"

#include <array>

#include "src/offline/ndjson_record.hpp"
#include "src/core/number_text.hpp"
#include "src/offline/text_util.hpp"
#include "src/telemetry/records.hpp"

namespace exo {
namespace {

using Kind = JsonField::Kind;

class NdjsonTraceReader {
 public:
  explicit NdjsonTraceReader(LineReader* reader) : reader_(reader) {
    result_.trace.source = reader->path();
  }

  TraceResult read() {
    std::string_view line;
    std::string problem;
    while (reader_->next(&line)) {
      if (trim(line).empty()) continue;
      if (!parse_record(line, &fields_, &problem)) return finish(problem);
      if (!fields_.type.is(Kind::kString)) return finish("record without a string 'type'");
      if (fields_.type.text == "sample") {
        if (!fields_.recorder_sample()) problem = sample();
      } else if (fields_.type.text == "event" && fields_.event.is(Kind::kString) &&
                 fields_.event.text == "mark") {
        problem = mark();
      }
      if (!problem.empty()) return finish(problem);
    }
    if (reader_->error().failed()) {
      result_.error = reader_->error();
    } else if (result_.trace.t_s.empty()) {
      result_.error = {kExitDataErr, reader_->path() + ": no sample records"};
    }
    return std::move(result_);
  }

 private:
  TraceResult finish(const std::string& problem) {
    result_.error = {kExitDataErr, reader_->where() + ": " + problem};
    return std::move(result_);
  }

  // Checks one sample and appends it; returns what is wrong, or "". Messages are
  // built only on the error path: this runs for every sample of a recording.
  std::string sample() {
    Trace& trace = result_.trace;
    if (!is_number(fields_.t)) return number_problem(fields_.t, "sample 't'");
    const double t_s = fields_.t.number;
    if (!trace.t_s.empty() && !(t_s > trace.t_s.back())) {
      return "t not increasing (" + number_text(t_s) + " after " +
             number_text(trace.t_s.back()) + ")";
    }
    const bool first = trace.t_s.empty();
    if (first) first_line_ = reader_->line_number();
    for (Arm arm : kArms) {
      const size_t a = static_cast<size_t>(index(arm));
      const ArmFields& fields = fields_.arms[a];
      const auto name = [arm](std::string_view member) {
        return std::string(arm_name(arm)) + "." + std::string(member);
      };
      if (fields.kind != Kind::kAbsent && fields.kind != Kind::kObject) {
        return "sample '" + std::string(arm_name(arm)) + "' is not an object";
      }
      const bool has_theta = fields.kind == Kind::kObject && !fields.theta_deg.is(Kind::kAbsent);
      const bool has_rate = has_theta && !fields.theta_dot_dps.is(Kind::kAbsent);
      if (first) {
        has_theta_[a] = has_theta;
        has_rate_[a] = has_rate;
      }
      if (has_theta != has_theta_[a]) return layout_problem(name("theta_deg"), has_theta);
      if (!has_theta) continue;
      if (has_rate != has_rate_[a]) return layout_problem(name("theta_dot_dps"), has_rate);
      if (!is_number(fields.theta_deg)) {
        return number_problem(fields.theta_deg, "sample " + name("theta_deg"));
      }
      const double theta_deg = fields.theta_deg.number;
      if (theta_deg < kTraceThetaMin_deg || theta_deg > kTraceThetaMax_deg) {
        return "sample " + name("theta_deg") + " " + number_text(theta_deg) + " deg is outside " +
               number_text(kTraceThetaMin_deg) + ".." + number_text(kTraceThetaMax_deg);
      }
      if (has_rate && !is_number(fields.theta_dot_dps)) {
        return number_problem(fields.theta_dot_dps, "sample " + name("theta_dot_dps"));
      }
    }
    if (first && !has_theta_[0] && !has_theta_[1]) {
      return "sample has neither left.theta_deg nor right.theta_deg";
    }
    trace.t_s.push_back(t_s);
    for (size_t a = 0; a < static_cast<size_t>(kArmCount); ++a) {
      if (has_theta_[a]) trace.theta_deg[a].push_back(fields_.arms[a].theta_deg.number);
      if (has_rate_[a]) trace.theta_dot_dps[a].push_back(fields_.arms[a].theta_dot_dps.number);
    }
    return "";
  }

  static bool is_number(const JsonField& field) { return field.is(Kind::kNumber); }

  // A member every sample must have exactly when the first sample has it.
  std::string layout_problem(const std::string& name, bool has) const {
    const std::string first = "the first sample (line " + std::to_string(first_line_) + ")";
    return has ? "sample has " + name + " but " + first + " has not"
               : "sample without " + name + " (" + first + " has it)";
  }

  std::string mark() {
    if (!is_number(fields_.t)) return number_problem(fields_.t, "mark 't'");
    if (!fields_.label.is(Kind::kString)) return "mark without a string 'label'";
    if (fields_.label.text.size() > static_cast<size_t>(kMaxLabelBytes)) {
      return "mark label longer than " + std::to_string(kMaxLabelBytes) + " bytes";
    }
    auto& marks = result_.trace.marks;
    const double t_s = fields_.t.number;
    if (!marks.empty() && t_s < marks.back().first) {
      return "mark t decreasing (" + number_text(t_s) + " after " +
             number_text(marks.back().first) + ")";
    }
    marks.emplace_back(t_s, fields_.label.text);
    return "";
  }

  LineReader* reader_;
  TraceResult result_;
  RecordFields fields_;
  size_t first_line_ = 0;
  std::array<bool, kArmCount> has_theta_{};
  std::array<bool, kArmCount> has_rate_{};
};

}  // namespace

TraceResult read_ndjson_trace(LineReader* reader) { return NdjsonTraceReader(reader).read(); }

}  // namespace exo
