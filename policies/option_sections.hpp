#pragma once
// The option sections, one registry: each row is a section's name (the scenario file's key,
// laxray.bench's keyword), its doc, its table over PolicyOptions (or the optimum's options) and
// the policies that read it. The policies' keywords (set_policy_option, laxray.Policy), the
// bench's sections (bench_sections: the scenario parser's keys, a result's config, --set,
// laxray.bench's keywords and help), PolicyInfo::sections and docs/options.md all come from it.
// The sections several policies read are rows here (option_sections.cpp); a policy's own section
// is part of its row of the built-in policies (registry.cpp), so a policy with an options
// section adds that one row (docs/architecture.md, "Adding a policy").
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "laxray/base/options.hpp"
#include "laxray/policies/policy.hpp"
#include "laxray/policies/policy_optimal.hpp"

namespace laxray {

struct OptionSection {
  std::string name;
  std::string doc;
  std::shared_ptr<const OptionTable<PolicyOptions>> table;  // a policy section's; or
  const OptionTable<OptimalOptions>* optimal = nullptr;     // the optimum's (bench only)
  // the policies that read it (a built-in row's name: "der" for every derN); empty: every policy
  std::vector<std::string> policies;
  // a result's config holds it whether or not one of its policies runs (false: only when one
  // runs, so the results without them keep their earlier form)
  bool always_written = true;
  // does policy `name` (canonical: "der2") read it?
  bool read_by(const std::string& name) const;
};

// OptionSection::always_written, named where a row sets it
constexpr bool kAlwaysWritten = true;
constexpr bool kWrittenWhenRun = false;

// a section over PolicyOptions: `table` (the options struct's own) reached through `member`;
// its name and readers are the row's (a built-in policy's own section: that policy's)
template <class T>
OptionSection policy_section(std::string doc, T PolicyOptions::*member, const OptionTable<T>& table,
                             bool always_written) {
  OptionSection s;
  s.doc = std::move(doc);
  s.table = std::make_shared<const OptionTable<PolicyOptions>>(
      OptionTable<PolicyOptions>::of(member, table));
  s.always_written = always_written;
  return s;
}
// the optimum's section: its table over OptimalOptions
OptionSection optimal_section(std::string doc, const OptionTable<OptimalOptions>& table,
                              bool always_written);

// every section, in the order docs/options.md lists them: those every policy reads, then each
// built-in policy's own in the built-in table's order
const std::vector<OptionSection>& option_sections();
// the built-in policies' own sections, named after their rows (registry.cpp)
std::vector<OptionSection> built_in_policy_sections();

}  // namespace laxray
