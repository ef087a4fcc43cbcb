#pragma once
// A bench's options as tables (base/options.hpp): the protocol's top-level keys and one section
// per component, each over BenchConfig (the sections: bench_sections(); every key: `laxray
// options`, docs/options.md). The policies' and the optimum's sections come from their registry
// (policies/option_sections.hpp); the generator's and the noise model's are their tables
// (engine/generator.hpp, engine/noise.hpp). The scenario parser (apply_bench_config_json), the
// result's config (bench_config_to_json), finalize_bench_config's validation, `laxray bench --set
// section.key=value`, laxray.bench's keywords and `laxray options` (docs/options.md) all read
// them.
#include <functional>
#include <string>
#include <vector>

#include "laxray/base/options.hpp"
#include "laxray/bench/bench_config.hpp"
#include "laxray/io/json_util.hpp"

namespace laxray {

struct BenchSection {
  std::string name;  // the scenario file's key; "" for the top-level keys
  std::string doc;
  const OptionTable<BenchConfig>* table;
  // a result's config holds the section (bench_config_to_json); always for the top level
  std::function<bool(const BenchConfig&)> written;
  std::string note;  // what docs/options.md says under the heading besides the table ("": none)
  // the section's JSON object over the config when it holds more than its table's keys (the
  // generator's shelf and camera, a noise file's own keys); null: the table's keys alone
  std::function<void(BenchConfig&, const Json&, const std::string& path)> read;
  // the section as a result's config writes it; null: the table's keys
  std::function<Json(const BenchConfig&)> write;
};

// the top-level section first, then one per component, in the order `laxray options` prints
const std::vector<BenchSection>& bench_sections();
// the section `name`; laxray::Error listing the sections otherwise (prefixed by `path`)
const BenchSection& bench_section(const std::string& name, const std::string& path);
// the protocol's row `key` (the top level's: "reveal", "max_actions", ...), for a front end that
// takes the same value outside a scenario file (laxray optimal, plan): one range, one message
// form ("--reveal must be a number in (0, 1] (got 2)", naming `path`)
const OptionSpec& protocol_spec(const std::string& key, const std::string& path);

}  // namespace laxray
