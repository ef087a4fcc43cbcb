// The policies' registry: the built-in policies' table (one row per policy) and the outside
// policies' name -> factory map (register_policy, policy.hpp) that make_policy consults after it.
#include <algorithm>
#include <map>
#include <mutex>

#include "laxray/base/error.hpp"
#include "laxray/policies/option_sections.hpp"
#include "laxray/policies/policy.hpp"
#include "laxray/policies/policy_common.hpp"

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

}  // namespace

const std::vector<PolicyInfo>& built_in_policies() {
  // name, summary, sections (filled in below from the sections' registry), privileged, factory
  static const std::vector<PolicyInfo> table = [] {
    std::vector<PolicyInfo> t = {
        {"scan",
         "Scan: push everything to one side, then to the other",
         {},
         false,
         make_scan_policy},
        {"gupta",
         "Gupta-2013: DAR on the seen occluders alone (no target-shape prior)",
         {},
         false,
         make_gupta_policy},
        {"mdar", "M-DAR: DAR without history (P'_t = P_t)", {}, false, make_mdar_policy},
        {"dar", "DAR: the push that uncovers the most mass of P'_t", {}, false, make_dar_policy},
        {"der",
         "DER-n: the push with the lowest predicted entropy n pushes ahead (der1, der2, ...)",
         {},
         false,
         make_der_policy},
        {"unveil",
         "Unveil (ours): the push that brings the possible poses closest to revealed",
         {},
         false,
         make_unveil_policy},
        {"belief",
         "belief (ours): plan on shelves sampled from the observation",
         {},
         false,
         make_belief_policy},
        {"random",
         "random (ours): a seeded pick among DAR's candidates, what DAR's choice is worth",
         {},
         false,
         make_random_policy},
        {"optimal",
         "the optimum: a search on the true state (a bound, bench only)",
         {},
         true,
         nullptr},
    };
    // each policy's sections: the every-policy ones, then its own (the optimum: its own only)
    for (PolicyInfo& p : t)
      for (const OptionSection& s : option_sections())
        if (s.policies.empty()
                ? !p.privileged
                : std::find(s.policies.begin(), s.policies.end(), p.name) != s.policies.end())
          p.sections.push_back(s.name);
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
