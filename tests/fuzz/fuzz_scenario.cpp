// libFuzzer target: the scenario (bench config) loader (apply_bench_config_json and
// finalize_bench_config, as `laxray bench --config` runs them) on arbitrary bytes. A bad file
// must be a laxray::Error, never a crash, a hang, undefined behaviour or another exception; an
// accepted configuration written back (bench_config_to_json, a result's "config") must read
// back as the same configuration.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "laxray/base/error.hpp"
#include "laxray/bench/bench.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  laxray::BenchConfig config;
  try {
    laxray::apply_bench_config_json(config, laxray::parse_json_text(text, "fuzz.json"),
                                    "fuzz.json");
    laxray::finalize_bench_config(config);
  } catch (const laxray::Error&) {
    return 0;
  }
  const laxray::Json written = laxray::bench_config_to_json(config);
  laxray::BenchConfig again;
  laxray::apply_bench_config_json(again, written, "rewritten.json");
  laxray::finalize_bench_config(again);
  if (laxray::bench_config_to_json(again) != written) {
    std::fprintf(stderr, "scenario does not round-trip:\n%s\n", written.dump(1).c_str());
    std::abort();
  }
  return 0;
}
