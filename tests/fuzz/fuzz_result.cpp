// libFuzzer target: the bench-result loader that compare, merge, --resume and the report read
// (bench_config_from_result, bench_rollouts_from_result) and compare's and merge's checks on top,
// on arbitrary bytes. A bad file must be a laxray::Error, never a crash, a hang, undefined
// behaviour, an unbounded allocation or another exception; an accepted result compared with
// itself has no discordant pair, and merges into the same rollouts.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "laxray/base/error.hpp"
#include "laxray/bench/bench_compare.hpp"
#include "laxray/bench/bench_result.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  laxray::Json result;
  try {
    result = laxray::parse_json_text(text, "fuzz.json");
    (void)laxray::bench_config_from_result(result, "fuzz.json");
    (void)laxray::bench_rollouts_from_result(result, "fuzz.json");
  } catch (const laxray::Error&) {
    return 0;
  }
  laxray::Json report;
  try {
    report = laxray::compare_bench_results(result, "a.json", result, "b.json");
  } catch (const laxray::Error&) {
    return 0;
  }
  for (const laxray::Json& p : report.at("policies"))
    if (p.at("b") != 0 || p.at("c") != 0 || p.at("verdict") != "no significant change") {
      std::fprintf(stderr, "a result compared with itself has discordant pairs\n");
      std::abort();
    }
  (void)laxray::compare_markdown(report);
  // a complete, checked result is its own merge
  const laxray::Json merged = laxray::merge_bench_results({result}, {"a.json"});
  if (merged.at("rollouts") != result.at("rollouts")) {
    std::fprintf(stderr, "a complete result does not merge into its own rollouts\n");
    std::abort();
  }
  return 0;
}
