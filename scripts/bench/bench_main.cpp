// exoctl_bench: the project's performance figures (performance.md), each a ratio
// against a reference measured side by side in the same run, with medians over
// interleaved repetitions. Prints; never asserts.
//
// Usage: exoctl_bench [--json] [--json-to PATH] [--quick] [--runs N] [--rt-runs N]
//                     [--profile PATH] [--flexos-profile PATH] [--no-rt] [--command TEXT]...
// --json-to also writes the JSON object of the same run to PATH, beside the table.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "scripts/bench/measurements.hpp"
#include "scripts/bench/notes.hpp"
#include "scripts/bench/protocol_bench.hpp"
#include "scripts/bench/realtime_measurements.hpp"
#include "src/devices/flexos/flexos_config.hpp"
#include "src/devices/hpulse/hpulse_config.hpp"

namespace {

namespace fs = std::filesystem;
using namespace exo;
using namespace exo::bench;

constexpr int kExitUsage = 64;
constexpr int kExitCantCreate = 73;
constexpr int kExitConfig = 78;
constexpr int kFullRuns = 7;
constexpr int kQuickRuns = 3;
constexpr int kRtRuns = 5;
constexpr long kMaxRuns = 1000;

struct Args {
  bool json = false;
  std::string json_to;  ///< "": no JSON file
  bool quick = false;
  int runs = 0;     ///< 0: kFullRuns, or kQuickRuns with --quick
  int rt_runs = 0;  ///< 0: kRtRuns
  bool rt = true;   ///< the real-time figures (1, 2, 3, 6)
  std::string profile;
  std::string flexos_profile;  ///< "": flexos.json beside the H-PULSE profile
  std::vector<std::string> commands;
};

bool parse_args(int argc, char** argv, Args* args) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--json") {
      args->json = true;
    } else if (arg == "--quick") {
      args->quick = true;
    } else if (arg == "--json-to" && has_value) {
      args->json_to = argv[++i];
    } else if (arg == "--no-rt") {
      args->rt = false;
    } else if ((arg == "--runs" || arg == "--rt-runs") && has_value) {
      char* end = nullptr;
      const long runs = std::strtol(argv[++i], &end, 10);
      if (*end != '\0' || runs < 1 || runs > kMaxRuns) {
        std::cerr << "exoctl_bench: " << arg << " " << argv[i] << ": expected a whole number 1.." << kMaxRuns << "\n";
        return false;
      }
      (arg == "--runs" ? args->runs : args->rt_runs) = static_cast<int>(runs);
    } else if (arg == "--profile" && has_value) {
      args->profile = argv[++i];
    } else if (arg == "--flexos-profile" && has_value) {
      args->flexos_profile = argv[++i];
    } else if (arg == "--command" && has_value) {
      args->commands.emplace_back(argv[++i]);
    } else {
      std::cerr << "exoctl_bench: unknown or incomplete option '" << arg
                << "' (--json, --json-to PATH, --quick, --runs N, --rt-runs N, --no-rt, --profile PATH,"
                   " --flexos-profile PATH, --command TEXT)\n";
      return false;
    }
  }
  return true;
}

/// profiles/hpulse.json beside the program's tree (as exoctl looks for it), else ./profiles.
std::string default_profile_path() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    for (const fs::path& dir : {exe.parent_path().parent_path() / "profiles", exe.parent_path() / "profiles"})
      if (fs::exists(dir / "hpulse.json", ec)) return (dir / "hpulse.json").string();
  }
  return "profiles/hpulse.json";
}

/// The profile's H-PULSE config, checked the way exoctl checks a session's profile.
Status check_profile(const Profile& profile, const std::string& path, Result<HpulseConfig>* config) {
  if (profile.device != "hpulse") return Status::Error(path + ": device: the profile is for '" + profile.device + "', not 'hpulse'");
  HpulseRig rig(1);
  if (Status s = rig.configure(profile); !s) return s;
  *config = hpulse_config_from_profile(profile);
  return config->status();
}

/// The Flexos profile, checked the way exoctl checks a session's profile.
Status check_flexos_profile(const Profile& profile, const std::string& path) {
  if (profile.device != "flexos")
    return Status::Error(path + ": device: the profile is for '" + profile.device + "', not 'flexos'");
  return flexos_config_from_profile(profile).status();
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  if (!parse_args(argc, argv, &args)) return kExitUsage;
  const std::string profile_path = args.profile.empty() ? default_profile_path() : args.profile;
  Result<Profile> profile = load_profile(profile_path);
  Result<HpulseConfig> config = Status::Error("not checked");
  const Status checked = profile.ok() ? check_profile(profile.value(), profile_path, &config) : profile.status();
  if (!checked) {
    std::cerr << "exoctl_bench: " << checked.message() << "\n";
    return kExitConfig;
  }

  Results results;
  results.machine = describe_machine();
  results.date = utc_now();
  results.build = build_description();
  results.load_start = load_average();
  results.quick = args.quick;
  results.runs = args.runs > 0 ? args.runs : (args.quick ? kQuickRuns : kFullRuns);
  results.profile_source = profile->source;
  results.commands = args.commands;
  if (results.commands.empty()) {
    std::string self = "exoctl_bench";
    for (int i = 1; i < argc; ++i) self += std::string(" ") + argv[i];
    results.commands.push_back(self);
  }

  const std::string flexos_path = args.flexos_profile.empty()
                                      ? (fs::path(profile_path).parent_path() / "flexos.json").string()
                                      : args.flexos_profile;
  Result<Profile> flexos = load_profile(flexos_path);
  const Status flexos_checked = flexos.ok() ? check_flexos_profile(flexos.value(), flexos_path) : flexos.status();
  if (!flexos_checked) {
    std::cerr << "exoctl_bench: " << flexos_checked.message() << "\n";
    return kExitConfig;
  }

  const auto progress = [&](const std::string& stage) {
    if (!args.json) std::cerr << "exoctl_bench: " << stage << "\n";
  };
  Plan plan;
  plan.profile = &profile.value();
  plan.flexos_profile = &flexos.value();
  plan.algo = config->algo;
  plan.quick = args.quick;
  plan.runs = results.runs;
  plan.exoctl = exoctl_beside_self();
  plan.protocol = "scripts/protocols/hpulse-session1.protocol";
  measure(plan, &results, progress);
  if (args.rt) {
    RealtimePlan rt;
    rt.flexos_profile = &flexos.value();
    rt.quick = args.quick;
    rt.runs = args.rt_runs > 0 ? args.rt_runs : kRtRuns;
    results.rt_runs = rt.runs;
    measure_realtime(rt, &results, progress);
  }
  results.load_end = load_average();
  results.notes = breakdown_notes(results);
  if (!args.json_to.empty()) {
    std::ofstream file(args.json_to);
    print_json(results, file);
    if (!file.flush()) {
      std::cerr << "exoctl_bench: " << args.json_to << ": cannot write\n";
      return kExitCantCreate;
    }
  }
  if (args.json)
    print_json(results, std::cout);
  else
    print_table(results, std::cout);
  return 0;
}
