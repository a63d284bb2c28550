// Fuzz target: the profile loader. Checks that a profile it accepts is written back
// as JSON it accepts again, with the same content.
#include <string>
#include <string_view>

#include "src/config/profile.hpp"
#include "tests/fuzz/fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const exo::Result<exo::Profile> profile = exo::parse_profile(text, "fuzz.json");
  if (!profile.ok()) {
    exo::fuzz::require(profile.status().message().starts_with("fuzz.json: "), "an error names the file");
    return 0;
  }
  const std::string json = profile.value().to_json();
  const exo::Result<exo::Profile> again = exo::parse_profile(json, "fuzz.json");
  exo::fuzz::require(again.ok(), "a written profile parses");
  exo::fuzz::require(again.value().to_json() == json, "a written profile round-trips");
  return 0;
}
