#pragma once
// The option tables (base/options.hpp) as JSON: a scenario file's section read through its
// table (unknown keys and bad values name themselves, one message form) and written back.
#include <set>
#include <string>

#include "laxray/base/options.hpp"
#include "laxray/io/json_util.hpp"

namespace laxray {

// `value` as the spec's kind (a JSON boolean, integer, number, non-negative integer or one of
// the choices); Error naming `path` otherwise. The range is checked by the table's set().
OptionValue option_value_from_json(const OptionSpec& spec, const Json& value,
                                   const std::string& path);
Json option_value_to_json(const OptionSpec& spec, const OptionValue& value);

// apply the keys of the JSON object `j` to `s` through `table` (`what` names the section in an
// unknown-key error; keys in `skip` are left to the caller), then check the table's invariants
template <class S>
void apply_options_json(const OptionTable<S>& table, S& s, const Json& j, const std::string& path,
                        const std::string& what, const std::set<std::string>& skip = {}) {
  if (!j.is_object()) throw Error(path + " must be a JSON object");
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (skip.count(it.key())) continue;
    const auto& row = table.row(it.key(), path, what);
    table.set(s, it.key(), option_value_from_json(row.spec, it.value(), path + "." + it.key()),
              path, what);
  }
  table.check_invariants(s, path);
}

// every option of `table` in `s`, as a JSON object
template <class S>
Json options_to_json(const OptionTable<S>& table, const S& s) {
  Json out = Json::object();
  for (const auto& row : table.rows())
    out[row.spec.key] = option_value_to_json(row.spec, row.get(s));
  return out;
}

}  // namespace laxray
