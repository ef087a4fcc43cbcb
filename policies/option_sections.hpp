#pragma once
// The option sections, one registry: each row is a section's name (the scenario file's key,
// laxray.bench's keyword), its doc, its table over PolicyOptions (or the optimum's options) and
// the policies that read it. The policies' keywords (set_policy_option, laxray.Policy), the
// bench's sections (bench_sections: the scenario parser's keys, a result's config, --set,
// laxray.bench's keywords and help), PolicyInfo::sections and docs/options.md all come from it,
// so a policy with an options section adds one row here (docs/architecture.md).
#include <string>
#include <vector>

#include "laxray/base/options.hpp"
#include "laxray/policies/policy.hpp"
#include "laxray/policies/policy_optimal.hpp"

namespace laxray {

struct OptionSection {
  std::string name;
  std::string doc;
  const OptionTable<PolicyOptions>* table = nullptr;     // a policy section's; or
  const OptionTable<OptimalOptions>* optimal = nullptr;  // the optimum's (bench only)
  // the policies that read it (a built-in row's name: "der" for every derN); empty: every policy
  std::vector<std::string> policies;
  // a result's config holds it whether or not one of its policies runs (false: only when one
  // runs, so the results without them keep their earlier form)
  bool always_written = true;
  // does policy `name` (canonical: "der2") read it?
  bool read_by(const std::string& name) const;
};

// every section, in the order docs/options.md lists them
const std::vector<OptionSection>& option_sections();

}  // namespace laxray
