#pragma once
// The entry point every fuzz target defines (libFuzzer's), and a check that stops the
// run when a property the target asserts does not hold.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace exo::fuzz {

/// Aborts (a crash libFuzzer records with its input) when `condition` is false.
inline void require(bool condition, const char* what) {
  if (condition) return;
  std::fprintf(stderr, "fuzz property failed: %s\n", what);
  std::abort();
}

}  // namespace exo::fuzz
