// The registry of outside policies (register_policy, policy.hpp): a name -> factory map that
// make_policy consults after the built-in names.
#include <map>
#include <mutex>

#include "laxray/base/error.hpp"
#include "laxray/policies/policy.hpp"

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
  if (name == "scan" || name == "gupta" || name == "mdar" || name == "dar" || name == "der" ||
      name == "unveil" || name == "belief" || name == "optimal")
    return true;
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
