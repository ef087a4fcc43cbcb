#pragma once
// The one byte hash of laxray: 64-bit FNV-1a, written as 16 lower-case hex digits. Trace hashes
// (bench/rollout.hpp) and plan set-up hashes (tools/plan.hpp) are this over JSON text.
#include <cstddef>
#include <cstdint>
#include <string>

namespace laxray {

uint64_t fnv1a(const std::string& bytes);
// the same over raw bytes, continuing from `h` (chain calls to hash several buffers as one)
constexpr uint64_t kFnv1aOffset = 0xcbf29ce484222325ull;
uint64_t fnv1a(const void* data, size_t bytes, uint64_t h = kFnv1aOffset);
// `value` as 16 lower-case hex digits
std::string hex16(uint64_t value);

}  // namespace laxray
