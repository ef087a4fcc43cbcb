#pragma once
// Counter-based random numbers: a stream is keyed by (base seed, key...) so a draw never
// depends on thread scheduling or on how many draws another stream made. Uniform doubles are
// built from raw bits (not std:: distributions, whose output differs between library versions).
#include <cstdint>
#include <initializer_list>

namespace laxray {

// splitmix64 finaliser: a bijective 64-bit mixer
inline uint64_t mix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// derive a stream key from a base seed and any number of integer keys
inline uint64_t stream_key(uint64_t seed, std::initializer_list<uint64_t> keys) {
  uint64_t h = mix64(seed ^ 0x6C61787261790000ull);
  for (uint64_t k : keys) h = mix64(h ^ mix64(k));
  return h;
}

class Rng {
 public:
  explicit Rng(uint64_t key) : key_(key) {}
  uint64_t next_u64() { return mix64(key_ ^ mix64(counter_++)); }
  // uniform in [0, 1) with 53 random bits
  double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // uniform integer in [lo, hi], inclusive (multiply-shift; bias below 2^-32 for small ranges)
  int64_t uniform_int(int64_t lo, int64_t hi) {
    const uint64_t span = static_cast<uint64_t>(hi - lo) + 1;
    // unsigned __int128 is a GCC / Clang extension: marked so, so that a user's -Wpedantic
    // (the installed header on a plain -I path, not a system one) does not flag it
    __extension__ typedef unsigned __int128 u128;
    const u128 product = static_cast<u128>(next_u64()) * span;
    return lo + static_cast<int64_t>(product >> 64);
  }

 private:
  uint64_t key_;
  uint64_t counter_ = 0;
};

}  // namespace laxray
