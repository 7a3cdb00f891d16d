// A 64-bit hash of text (FNV-1a), printed as 16 hex digits: the identity of a scenario, a table or
// a run's inputs in checkpoint keys and in a model's provenance. Not cryptographic.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace tandemtune {

std::uint64_t Fnv1a(std::string_view text, std::uint64_t seed = 1469598103934665603ull);

/// Fnv1a(text) as 16 hex digits.
std::string HashText(std::string_view text);

}  // namespace tandemtune
