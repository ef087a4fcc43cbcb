// The policies' registry: the built-in policies' table (one row per policy: its name, summary,
// factory and own option section) and the outside policies' name -> factory map
// (register_policy, policy.hpp) that make_policy consults after it.
#include <algorithm>
#include <map>
#include <mutex>
#include <optional>

#include "laxray/base/error.hpp"
#include "laxray/policies/option_sections.hpp"
#include "laxray/policies/policy.hpp"
#include "laxray/policies/policy_belief.hpp"
#include "laxray/policies/policy_dar.hpp"
#include "laxray/policies/policy_darss.hpp"
#include "laxray/policies/policy_der.hpp"
#include "laxray/policies/policy_gupta.hpp"
#include "laxray/policies/policy_mctsss.hpp"
#include "laxray/policies/policy_optimal.hpp"
#include "laxray/policies/policy_random.hpp"
#include "laxray/policies/policy_scan.hpp"
#include "laxray/policies/policy_unveil.hpp"

namespace laxray {

namespace {

struct Registry {
  std::mutex mutex;
  std::map<std::string, PolicyFactory> factories;
};

Registry& registry() {
  static Registry r;
  return r;
}

// the built-in names and "der" + digits are make_policy's own
bool built_in_name(const std::string& name) {
  for (const PolicyInfo& p : built_in_policies())
    if (p.name == name) return true;
  if (name.size() > 3 && name.compare(0, 3, "der") == 0) {
    for (size_t i = 3; i < name.size(); ++i)
      if (name[i] < '0' || name[i] > '9') return false;
    return true;
  }
  return false;
}

bool valid_name(const std::string& name) {
  if (name.empty() || name.size() > 32 || name[0] < 'a' || name[0] > 'z') return false;
  for (char c : name)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  return true;
}

// One row per built-in policy, in the order the bench, `laxray policies` and `--policies` list
// them: its name, its one-line summary, its factory (none: the optimum, the bench's own search on
// the true state), its own option section if it has one (named after the row, read by it alone)
// and whether it is that privileged search. Its options struct is a PolicyOptions member
// (policy.hpp): options travel by value into every rollout's policy.
struct BuiltInRow {
  std::string name, summary;
  PolicyFactory make;
  std::optional<OptionSection> section = std::nullopt;
  bool privileged = false;
};

const std::vector<BuiltInRow>& built_in_rows() {
  using P = PolicyOptions;
  static const std::vector<BuiltInRow> rows = {
      {"scan", "Scan: push everything to one side, then to the other", make_scan_policy},
      {"gupta", "Gupta-2013: DAR on the seen occluders alone (no target-shape prior)",
       make_gupta_policy,
       policy_section("Gupta-2013's occupancy reading; written only when it runs", &P::gupta,
                      gupta_option_table(), kWrittenWhenRun)},
      {"mdar", "M-DAR: DAR without history (P'_t = P_t)", make_mdar_policy},
      {"dar", "DAR: the push that uncovers the most mass of P'_t", make_dar_policy},
      {"der", "DER-n: the push with the lowest predicted entropy n pushes ahead (der1, der2, ...)",
       make_der_policy,
       policy_section("DER-n's variant", &P::der, der_option_table(), kAlwaysWritten)},
      {"unveil", "Unveil (ours): the push that brings the possible poses closest to revealed",
       make_unveil_policy,
       policy_section("Unveil (docs/unveil.md)", &P::unveil, unveil_option_table(),
                      kAlwaysWritten)},
      {"belief", "belief (ours): plan on shelves sampled from the observation", make_belief_policy,
       policy_section("belief (docs/belief.md); run only when listed", &P::belief,
                      belief_option_table(), kWrittenWhenRun)},
      {"random", "random (ours): a seeded pick among DAR's candidates, what DAR's choice is worth",
       make_random_policy,
       policy_section("the random baseline's picks; run only when listed", &P::random,
                      random_option_table(), kWrittenWhenRun)},
      {"darss",
       "DARSS (ours, stacked shelves): DAR's area reduction over pushes and pick-and-places",
       make_darss_policy,
       policy_section("DARSS (docs/stacked.md); run only when listed", &P::darss,
                      darss_option_table(), kWrittenWhenRun)},
      {"mctsss",
       "MCTSSS (ours, stacked shelves): UCT over pushes and pick-and-places on predictions",
       make_mctsss_policy,
       policy_section("MCTSSS (docs/stacked.md); run only when listed", &P::mctsss,
                      mctsss_option_table(), kWrittenWhenRun)},
      {"optimal", "the optimum: a search on the true state (a bound, bench only)", nullptr,
       optimal_section("the optimum's search (docs/optimum.md); run only when listed",
                       optimal_option_table(), kWrittenWhenRun),
       true},  // privileged: the bench's own search
  };
  return rows;
}

}  // namespace

std::vector<OptionSection> built_in_policy_sections() {
  std::vector<OptionSection> out;
  for (const BuiltInRow& r : built_in_rows()) {
    if (!r.section) continue;
    OptionSection s = *r.section;
    s.name = r.name;
    s.policies = {r.name};
    out.push_back(std::move(s));
  }
  return out;
}

const std::vector<PolicyInfo>& built_in_policies() {
  static const std::vector<PolicyInfo> table = [] {
    std::vector<PolicyInfo> t;
    for (const BuiltInRow& r : built_in_rows()) {
      PolicyInfo p{r.name, r.summary, {}, r.privileged, r.make};
      // its sections: the every-policy ones, then its own (the optimum: its own only)
      for (const OptionSection& s : option_sections())
        if (s.policies.empty()
                ? !p.privileged
                : std::find(s.policies.begin(), s.policies.end(), p.name) != s.policies.end())
          p.sections.push_back(s.name);
      t.push_back(std::move(p));
    }
    return t;
  }();
  return table;
}

void register_policy(const std::string& name, PolicyFactory factory) {
  if (!valid_name(name))
    throw Error("register_policy: policy name \"" + name +
                "\" must be [a-z0-9_], start with a letter, at most 32 characters");
  if (built_in_name(name))
    throw Error("register_policy: \"" + name + "\" is a built-in policy name");
  if (!factory) throw Error("register_policy: policy \"" + name + "\" has no factory");
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  r.factories[name] = std::move(factory);
}

bool unregister_policy(const std::string& name) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  return r.factories.erase(name) > 0;
}

std::vector<std::string> registered_policies() {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<std::string> names;
  for (const auto& [name, f] : r.factories) names.push_back(name);
  return names;
}

std::unique_ptr<Policy> make_registered_policy(const std::string& name, Perception& perception,
                                               const PolicyOptions& options) {
  PolicyFactory factory;
  {
    Registry& r = registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    auto it = r.factories.find(name);
    if (it == r.factories.end()) return nullptr;
    factory = it->second;  // a copy: the call runs unlocked
  }
  std::unique_ptr<Policy> p = factory(perception, options);
  if (!p) throw Error("policy " + name + ": its factory returned no policy");
  return p;
}

}  // namespace laxray
