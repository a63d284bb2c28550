#include "scripts/bench/encoder_bench.hpp"

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "scripts/bench/bench_stats.hpp"
#include "src/core/rng.hpp"
#include "src/telemetry/ndjson_encoder.hpp"
#include "src/telemetry/sink.hpp"

namespace exo::bench {
namespace {

constexpr const char* kArmFields[] = {"theta_deg", "theta_dot_dps", "level_cmd", "level",
                                      "spring_mm", "tau_Nm", "effort_Nm", "load_kg"};
constexpr int kTopLevelValues = 6;  // type, v, t, seq, mode, state

nlohmann::json sample_json(const Sample& sample, uint64_t seq) {
  nlohmann::json j;
  j["type"] = "sample";
  j["v"] = kTelemetrySchemaVersion;
  j["t"] = sample.t_s;
  j["seq"] = seq;
  j["mode"] = mode_name(sample.mode);
  j["state"] = safety_state_name(sample.state);
  for (Arm arm : kArms) {
    const ArmSample& a = sample.arm[static_cast<size_t>(index(arm))];
    nlohmann::json side;
    side["theta_deg"] = a.theta_deg;
    side["theta_dot_dps"] = a.theta_dot_dps;
    side["level_cmd"] = a.level_cmd;
    side["level"] = a.level;
    side["spring_mm"] = a.spring_mm;
    side["tau_Nm"] = a.tau_Nm;
    side["effort_Nm"] = a.effort_Nm;
    side["load_kg"] = a.load_kg;
    j[std::string(arm_name(arm))] = std::move(side);
  }
  return j;
}

/// "" when `line` parses to exactly the sample's values, else the first difference.
std::string compare(const std::string& what, const std::string& line, const Sample& sample, uint64_t seq) {
  const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return what + ": not a JSON object: " + line;
  const auto number = [](const nlohmann::json& object, const char* key, double* value) {
    const auto it = object.find(key);
    if (it == object.end() || !it->is_number()) return false;
    *value = it->get<double>();
    return true;
  };
  if (j.size() != static_cast<size_t>(kTopLevelValues + kArmCount)) return what + ": wrong number of members";
  if (j.value("type", "") != "sample" || j.value("mode", "") != mode_name(sample.mode))
    return what + ": type or mode differs";
  double v = 0, t = 0, s = 0;
  if (!number(j, "v", &v) || v != kTelemetrySchemaVersion) return what + ": v differs";
  if (!number(j, "t", &t) || t != sample.t_s) return what + ": t differs";
  if (!number(j, "seq", &s) || s != static_cast<double>(seq)) return what + ": seq differs";
  for (Arm arm : kArms) {
    const ArmSample& a = sample.arm[static_cast<size_t>(index(arm))];
    const auto side = j.find(std::string(arm_name(arm)));
    if (side == j.end() || !side->is_object() || side->size() != std::size(kArmFields))
      return what + ": " + std::string(arm_name(arm)) + " differs";
    const double expected[] = {a.theta_deg, a.theta_dot_dps, static_cast<double>(a.level_cmd),
                               static_cast<double>(a.level), a.spring_mm, a.tau_Nm, a.effort_Nm, a.load_kg};
    static_assert(sizeof(expected) / sizeof(expected[0]) == std::size(kArmFields));
    for (size_t f = 0; f < std::size(kArmFields); ++f) {
      double value = 0;
      if (!number(*side, kArmFields[f], &value) || value != expected[f])
        return what + ": " + std::string(arm_name(arm)) + "." + kArmFields[f] + " differs: " + line;
    }
  }
  return "";
}

}  // namespace

std::vector<Sample> make_samples(size_t count, uint64_t seed) {
  Rng rng(seed);
  std::vector<Sample> samples(count);
  for (size_t i = 0; i < count; ++i) {
    Sample& s = samples[i];
    s.tick = 123'456 + i;
    s.t_s = static_cast<double>(s.tick) / 1000.0 + rng.uniform() * 1e-7;
    s.mode = static_cast<Mode>(i % 3);
    for (ArmSample& a : s.arm) {
      a.theta_deg = rng.uniform(0, 180);
      a.theta_dot_dps = rng.uniform(-400, 400);
      a.level_cmd = static_cast<int>(rng.next() % 7);
      a.level = static_cast<int>(rng.next() % 8) - 1;
      a.spring_mm = rng.uniform(0, 12);
      a.tau_Nm = rng.uniform(0, 6) * std::sin(rng.uniform(0, 3));
      a.effort_Nm = rng.uniform(-4, 14);  // extensor to flexor, as the simulated subject gives
      a.load_kg = static_cast<double>(rng.next() % 3) * 2.5;  // 0, 2.5 or 5 kg
    }
  }
  return samples;
}

std::string check_round_trip(const std::vector<Sample>& samples) {
  for (size_t i = 0; i < samples.size(); ++i) {
    std::string ours;
    encode_sample(samples[i], i, kHpulseSampleFields, &ours);
    if (ours.empty() || ours.back() != '\n') return "encode_sample: line does not end with a newline";
    ours.pop_back();
    if (std::string e = compare("encode_sample", ours, samples[i], i); !e.empty()) return e;
    if (std::string e = compare("nlohmann dump", sample_json(samples[i], i).dump(), samples[i], i); !e.empty())
      return e;
  }
  return "";
}

Timing time_encoder(const std::vector<Sample>& samples, uint64_t records) {
  std::string out;
  out.reserve(2 * FileSink::kFlushBytes);
  double bytes = 0;
  const Stopwatch watch;
  for (uint64_t i = 0; i < records; ++i) {
    encode_sample(samples[i % samples.size()], i, kHpulseSampleFields, &out);
    if (out.size() >= FileSink::kFlushBytes) {
      bytes += static_cast<double>(out.size());
      out.clear();
    }
  }
  const Timing elapsed = watch.elapsed();
  escape(bytes + static_cast<double>(out.size()));
  return elapsed;
}

Timing time_nlohmann(const std::vector<Sample>& samples, uint64_t records) {
  std::string out;
  out.reserve(2 * FileSink::kFlushBytes);
  double bytes = 0;
  const Stopwatch watch;
  for (uint64_t i = 0; i < records; ++i) {
    out += sample_json(samples[i % samples.size()], i).dump();
    out += '\n';
    if (out.size() >= FileSink::kFlushBytes) {
      bytes += static_cast<double>(out.size());
      out.clear();
    }
  }
  const Timing elapsed = watch.elapsed();
  escape(bytes + static_cast<double>(out.size()));
  return elapsed;
}

Timing time_nlohmann_dump_only(const std::vector<Sample>& samples, uint64_t records) {
  std::vector<nlohmann::json> built;
  built.reserve(samples.size());
  for (size_t i = 0; i < samples.size(); ++i) built.push_back(sample_json(samples[i], i));
  std::string out;
  out.reserve(2 * FileSink::kFlushBytes);
  double bytes = 0;
  const Stopwatch watch;
  for (uint64_t i = 0; i < records; ++i) {
    out += built[i % built.size()].dump();
    out += '\n';
    if (out.size() >= FileSink::kFlushBytes) {
      bytes += static_cast<double>(out.size());
      out.clear();
    }
  }
  const Timing elapsed = watch.elapsed();
  escape(bytes + static_cast<double>(out.size()));
  return elapsed;
}

Timing time_file_sink(const std::vector<Sample>& samples, uint64_t records, const std::string& path,
                      uint64_t* written) {
  std::string batch;
  for (size_t i = 0; i < samples.size(); ++i) encode_sample(samples[i], i, kHpulseSampleFields, &batch);
  Result<std::unique_ptr<FileSink>> sink = FileSink::open(path);
  *written = 0;
  if (!sink.ok()) return {};
  bool ok = true;
  const Stopwatch watch;
  for (; *written < records && ok; *written += samples.size())
    ok = sink.value()->write(batch).ok() && sink.value()->flush().ok();
  const Timing elapsed = watch.elapsed();
  sink.value().reset();
  std::error_code ec;
  std::filesystem::remove(path, ec);
  if (!ok) *written = 0;
  return elapsed;
}

int sample_record_values() { return kTopLevelValues + kArmCount * static_cast<int>(std::size(kArmFields)); }

}  // namespace exo::bench
