// The registry of option sections (option_sections.hpp): the sections several policies read,
// then the built-in policies' own (their rows, registry.cpp).
#include "laxray/policies/option_sections.hpp"

#include <algorithm>

namespace laxray {

bool OptionSection::read_by(const std::string& name) const {
  if (policies.empty()) return true;
  const PolicyInfo* p = built_in_policy(name);
  const std::string row = p ? p->name : name;
  return std::find(policies.begin(), policies.end(), row) != policies.end();
}

OptionSection optimal_section(std::string doc, const OptionTable<OptimalOptions>& table,
                              bool always_written) {
  OptionSection s;
  s.doc = std::move(doc);
  s.optimal = &table;
  s.always_written = always_written;
  return s;
}

const std::vector<OptionSection>& option_sections() {
  using P = PolicyOptions;
  static const std::vector<OptionSection> sections = [] {
    // the sections every policy reads: no policies named
    auto shared = [](const char* name, OptionSection s) {
      s.name = name;
      return s;
    };
    std::vector<OptionSection> out = {
        shared("candidates", policy_section("candidate pushes, every policy's", &P::candidates,
                                            candidate_option_table(), kAlwaysWritten)),
        shared("history", policy_section("how P'_t is kept, every policy's that keeps it",
                                         &P::history, history_option_table(), kAlwaysWritten))};
    for (OptionSection& s : built_in_policy_sections()) out.push_back(std::move(s));
    return out;
  }();
  return sections;
}

}  // namespace laxray
