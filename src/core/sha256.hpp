#pragma once
/// \file
/// SHA-256 (FIPS 180-4) of a byte string, for the protocol's and the profile's
/// fingerprints in recording headers. Not real-time.
#include <string>
#include <string_view>

namespace exo {

/// The SHA-256 digest of `bytes` as 64 lowercase hex digits.
std::string sha256_hex(std::string_view bytes);

}  // namespace exo
