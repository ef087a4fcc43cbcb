#include "laxray/io/policy_state.hpp"

#include "laxray/base/error.hpp"

namespace laxray {

Json policy_state_to_json(const PolicyState& state) {
  Json j = Json::object();
  for (const auto& [key, values] : state) j[key] = values;
  return j;
}

PolicyState policy_state_from_json(const Json& j, const std::string& path) {
  if (!j.is_object()) throw Error(path + " must be a JSON object");
  PolicyState state;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string at = path + "." + it.key();
    if (!it.value().is_array()) throw Error(at + " must be an array of numbers");
    std::vector<double>& v = state[it.key()];
    for (size_t i = 0; i < it.value().size(); ++i)
      v.push_back(as_number(it.value()[i], at + "[" + std::to_string(i) + "]"));
  }
  return state;
}

}  // namespace laxray
