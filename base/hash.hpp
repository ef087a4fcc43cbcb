#pragma once
// The one byte hash of laxray: 64-bit FNV-1a, written as 16 lower-case hex digits. Trace hashes
// (bench/rollout.hpp) and plan set-up hashes (tools/plan.hpp) are this over JSON text.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

namespace laxray {

uint64_t fnv1a(const std::string& bytes);
// the same over raw bytes, continuing from `h` (chain calls to hash several buffers as one)
constexpr uint64_t kFnv1aOffset = 0xcbf29ce484222325ull;
uint64_t fnv1a(const void* data, size_t bytes, uint64_t h = kFnv1aOffset);
// `value` as 16 lower-case hex digits
std::string hex16(uint64_t value);

// A bucket hash of `n` object positions, for the searches' memo of states (the optimum's and
// belief's exact search): FNV-1a over each double's bits with a shift mix; equal positions
// (bit for bit) hash equally. Bucket order only: no result depends on it.
inline uint64_t position_hash(const double* x, size_t n) {
  uint64_t h = 1469598103934665603ull;  // the searches' seed since they were written
  for (size_t i = 0; i < n; ++i) {
    uint64_t bits;
    std::memcpy(&bits, x + i, sizeof bits);
    h = (h ^ bits) * 1099511628211ull;
    h ^= h >> 29;
  }
  return h;
}

}  // namespace laxray
