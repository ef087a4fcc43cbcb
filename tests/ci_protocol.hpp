#pragma once
// The CI regression protocol (scenarios/ci_regression.json) as the tests run it. The sanitizer
// build runs its first 10 scenes per occluder count only (scene k's seed does not depend on the
// scene count, so their trace hashes are the baseline's): the full protocol there would take
// most of CI's time.
#include <string>

#include "laxray/bench/bench.hpp"
#include "laxray/io/json_util.hpp"

namespace laxray::test {

#ifdef LAXRAY_TEST_SANITIZED
constexpr bool kCiSubset = true;
#else
constexpr bool kCiSubset = false;
#endif
constexpr int kCiSubsetScenes = 10;

// the protocol, or its subset when `subset` (and in the sanitizer build)
inline BenchConfig ci_protocol(bool subset = kCiSubset) {
  const std::string root = LAXRAY_SOURCE_DIR;
  BenchConfig config;
  apply_bench_config_json(config, read_json_file(root + "/scenarios/ci_regression.json"),
                          "scenarios/ci_regression.json");
  if (subset) config.scenes = kCiSubsetScenes;
  finalize_bench_config(config);
  return config;
}

inline Json ci_baseline() {
  return read_json_file(std::string(LAXRAY_SOURCE_DIR) + "/tests/baselines/ci_regression.json");
}

}  // namespace laxray::test
