// Policy's defaults, the built-in policies' shared memory handling, make_policy and the policies'
// options by key (their tables: option_sections.cpp).
#include "laxray/policies/policy.hpp"

#include <cctype>
#include <set>

#include "laxray/base/error.hpp"
#include "laxray/policies/option_sections.hpp"
#include "laxray/policies/policy_common.hpp"

namespace laxray {

void Policy::restore_state(const PolicyState& state, const std::string& source) {
  if (!state.empty())
    throw Error(source + ": policy " + name() + " keeps no memory (got key \"" +
                state.begin()->first + "\")");
}

PolicyState MemoryPolicy::save_state() const {
  PolicyState s;
  memory_.save(s);
  save_own(s);
  return s;
}

void MemoryPolicy::restore_state(const PolicyState& state, const std::string& source) {
  std::set<std::string> known(SearchMemory::keys().begin(), SearchMemory::keys().end());
  for (const std::string& k : own_keys()) known.insert(k);
  for (const auto& [key, v] : state)
    if (!known.count(key))
      throw Error(source + ": unknown key \"" + key + "\" for policy " + name());
  SearchMemory m;
  m.restore(state, source);
  restore_own(state, source);
  memory_ = std::move(m);
}

namespace {

// "der" + digits -> horizon, or 0 when the name is not of that form
int der_horizon(const std::string& name) {
  if (name.size() <= 3 || name.compare(0, 3, "der") != 0) return 0;
  for (size_t i = 3; i < name.size(); ++i)
    if (!std::isdigit(static_cast<unsigned char>(name[i]))) return 0;
  if (name.size() > 6) return 0;
  return std::stoi(name.substr(3));
}

}  // namespace

const PolicyInfo* built_in_policy(const std::string& name) {
  const std::string key = der_horizon(name) > 0 ? "der" : name;
  for (const PolicyInfo& p : built_in_policies())
    if (p.name == key) return &p;
  return nullptr;
}

std::string canonical_policy_name(const std::string& name, int horizon) {
  if (name == "der") return "der" + std::to_string(horizon);
  return name;
}

std::unique_ptr<Policy> make_policy(const std::string& name, Perception& perception,
                                    PolicyOptions options) {
  if (const PolicyInfo* p = built_in_policy(name)) {
    if (p->privileged)
      throw Error("policy " + name + ": " + p->summary + "; the bench runs it, it is no Policy");
    if (p->name == "der") {
      if (name != "der") options.horizon = der_horizon(name);
      if (options.horizon < 1 || options.horizon > kMaxDerHorizon)
        throw Error("policy " + name + ": the DER horizon must be in [1, " +
                    std::to_string(kMaxDerHorizon) + "]");
    }
    return p->make(perception, options);
  }
  // an outside project's policy (register_policy)
  if (std::unique_ptr<Policy> p = make_registered_policy(name, perception, options)) return p;
  throw Error("unknown policy \"" + name + "\" (" + policy_names_text() + ")");
}

std::string policy_names_text() {
  std::string s;
  for (const PolicyInfo& p : built_in_policies())
    s += (s.empty() ? "" : ", ") +
         (p.name == "der" ? std::string("der1, der2, der3, derN") : p.name);
  for (const std::string& r : registered_policies()) s += ", " + r;
  return s;
}

std::vector<std::string> policy_names() {
  std::vector<std::string> names;
  for (const PolicyInfo& p : built_in_policies()) {
    if (p.name == "der") {
      names.insert(names.end(), {"der1", "der2", "der3"});
    } else {
      names.push_back(p.name);
    }
  }
  for (const std::string& r : registered_policies()) names.push_back(r);
  return names;
}

const OptionTable<PolicyOptions>& policy_option_table(const std::string& section) {
  std::string known;
  for (const OptionSection& s : option_sections()) {
    if (!s.table) continue;
    if (s.name == section) return *s.table;
    known += (known.empty() ? "" : ", ") + s.name;
  }
  throw Error("policy options: unknown section \"" + section + "\" (" + known + ")");
}

namespace {

// the table of policy `name` that holds `key` (its own sections first, then candidates)
const OptionTable<PolicyOptions>& table_of(const std::string& name, const std::string& key,
                                           const std::string& source) {
  // its own sections first, then history's and candidates' (PolicyInfo::sections backwards)
  std::vector<std::string> sections = {"candidates", "history"};
  if (const PolicyInfo* p = built_in_policy(name); p && !p->privileged) sections = p->sections;
  std::string known;
  for (auto it = sections.rbegin(); it != sections.rend(); ++it) {
    const std::string& s = *it;
    const OptionTable<PolicyOptions>& t = policy_option_table(s);
    if (t.find(key)) return t;
    for (const std::string& k : t.keys()) known += (known.empty() ? "" : ", ") + k;
  }
  throw Error(source + ": unknown option \"" + key + "\" of policy " + name + " (known: " + known +
              ")");
}

}  // namespace

const OptionSpec& policy_option_spec(const std::string& name, const std::string& key,
                                     const std::string& source) {
  return table_of(name, key, source).find(key)->spec;
}

void set_policy_option(const std::string& name, PolicyOptions& options, const std::string& key,
                       const OptionValue& value, const std::string& source) {
  table_of(name, key, source).set(options, key, value, source, "policy " + name);
}

}  // namespace laxray
