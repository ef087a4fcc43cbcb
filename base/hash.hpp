#pragma once
// The one byte hash of laxray: 64-bit FNV-1a, written as 16 lower-case hex digits. Trace hashes
// (bench/rollout.hpp) and plan set-up hashes (tools/plan.hpp) are this over JSON text.
#include <cstdint>
#include <string>

namespace laxray {

uint64_t fnv1a(const std::string& bytes);
// `value` as 16 lower-case hex digits
std::string hex16(uint64_t value);

}  // namespace laxray
