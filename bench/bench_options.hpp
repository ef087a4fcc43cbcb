#pragma once
// A bench's options as tables (base/options.hpp): the protocol's top-level keys and one section
// per component, each over BenchConfig (the sections: bench_sections(); every key: `laxray
// options`, docs/options.md). The
// scenario parser (apply_bench_config_json), the result's config (bench_config_to_json),
// finalize_bench_config's validation, `laxray bench --set section.key=value`, laxray.bench's
// keywords and `laxray options` (docs/options.md) all read them.
#include <string>
#include <vector>

#include "laxray/base/options.hpp"
#include "laxray/bench/bench_config.hpp"

namespace laxray {

struct BenchSection {
  std::string name;  // the scenario file's key; "" for the top-level keys
  std::string doc;
  const OptionTable<BenchConfig>* table;
};

// the top-level section first, then one per component, in the order `laxray options` prints
const std::vector<BenchSection>& bench_sections();
// the section `name`; laxray::Error listing the sections otherwise (prefixed by `path`)
const BenchSection& bench_section(const std::string& name, const std::string& path);

}  // namespace laxray
