// The registry of option sections (option_sections.hpp): one row per section.
#include "laxray/policies/option_sections.hpp"

#include <algorithm>

namespace laxray {

bool OptionSection::read_by(const std::string& name) const {
  if (policies.empty()) return true;
  const PolicyInfo* p = built_in_policy(name);
  const std::string row = p ? p->name : name;
  return std::find(policies.begin(), policies.end(), row) != policies.end();
}

const std::vector<OptionSection>& option_sections() {
  using P = PolicyOptions;
  // each policy's table reached through its PolicyOptions member
  static const OptionTable<P> candidates =
                                  OptionTable<P>::of(&P::candidates, candidate_option_table()),
                              history = OptionTable<P>::of(&P::history, history_option_table()),
                              der = OptionTable<P>::of(&P::der, der_option_table()),
                              unveil = OptionTable<P>::of(&P::unveil, unveil_option_table()),
                              belief = OptionTable<P>::of(&P::belief, belief_option_table()),
                              random = OptionTable<P>::of(&P::random, random_option_table()),
                              gupta = OptionTable<P>::of(&P::gupta, gupta_option_table());
  static const std::vector<OptionSection> sections = {
      {"candidates", "candidate pushes, every policy's", &candidates, nullptr, {}, true},
      {"history", "how P'_t is kept, every policy's that keeps it", &history, nullptr, {}, true},
      {"der", "DER-n's variant", &der, nullptr, {"der"}, true},
      {"unveil", "Unveil (docs/unveil.md)", &unveil, nullptr, {"unveil"}, true},
      {"belief",
       "belief (docs/belief.md); run only when listed",
       &belief,
       nullptr,
       {"belief"},
       false},
      {"random",
       "the random baseline's picks; run only when listed",
       &random,
       nullptr,
       {"random"},
       false},
      {"gupta",
       "Gupta-2013's occupancy reading; written only when it runs",
       &gupta,
       nullptr,
       {"gupta"},
       false},
      {"optimal",
       "the optimum's search (docs/optimum.md); run only when listed",
       nullptr,
       &optimal_option_table(),
       {"optimal"},
       false},
  };
  return sections;
}

}  // namespace laxray
