// A bench's configuration from and to JSON, its --set settings and its validation
// (bench/bench.hpp; the option tables: bench/bench_options.hpp).
#include <algorithm>
#include <set>
#include <sstream>

#include "laxray/base/error.hpp"
#include "laxray/bench/bench.hpp"
#include "laxray/bench/bench_options.hpp"
#include "laxray/io/config_json.hpp"
#include "laxray/io/options_json.hpp"
#include "laxray/perception/perception.hpp"
#include "laxray/policies/policy.hpp"

namespace laxray {

namespace {

std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');) {
    item.erase(0, item.find_first_not_of(" \t"));
    item.erase(item.find_last_not_of(" \t") + 1);
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

}  // namespace

void parse_shard(const std::string& text, int& index, int& count) {
  const std::string help =
      "--shard \"" + text + "\": expected i/n with 0 <= i < n (0-based), e.g. 0/4";
  const size_t slash = text.find('/');
  if (slash == std::string::npos || slash == 0 || slash + 1 >= text.size()) throw Error(help);
  const std::string a = text.substr(0, slash), b = text.substr(slash + 1);
  auto digits = [](const std::string& s) {
    return !s.empty() && s.size() <= 6 && s.find_first_not_of("0123456789") == std::string::npos;
  };
  if (!digits(a) || !digits(b)) throw Error(help);
  index = std::stoi(a);
  count = std::stoi(b);
  if (count < 1 || index >= count) throw Error(help);
}

namespace {

// the keys a scenario's top level holds besides its table's: the file's own, the policies, the
// shard and the sections (bench_sections: the components' and the simulator's)
const std::set<std::string>& structured_keys() {
  static const std::set<std::string> keys = [] {
    std::set<std::string> k = {"format", "version", "description", "comment", "policies", "shard"};
    for (const BenchSection& s : bench_sections())
      if (!s.name.empty()) k.insert(s.name);
    return k;
  }();
  return keys;
}

}  // namespace

void apply_bench_config_json(BenchConfig& c, const Json& j, const std::string& src) {
  if (!j.is_object()) throw Error(src + " must be a JSON object");
  const BenchSection& top = bench_section("", src);
  const std::set<std::string>& structured = structured_keys();
  for (auto it = j.begin(); it != j.end(); ++it)
    if (!structured.count(it.key()) && !top.table->find(it.key()))
      throw Error(src + ": unknown bench key \"" + it.key() + "\"");
  apply_options_json(*top.table, c, j, src, "bench", structured);
  for (const BenchSection& s : bench_sections()) {
    if (s.name.empty() || !j.contains(s.name)) continue;
    if (s.read)
      s.read(c, j[s.name], src + "." + s.name);
    else
      apply_options_json(*s.table, c, j[s.name], src + "." + s.name, s.name);
  }
  if (j.contains("policies")) {
    const Json& p = j["policies"];
    if (p.is_string()) {
      c.policies = split_commas(p.get<std::string>());
    } else if (p.is_array()) {
      c.policies.clear();
      for (size_t i = 0; i < p.size(); ++i) {
        if (!p[i].is_string())
          throw Error(src + ".policies[" + std::to_string(i) + "] must be a string");
        c.policies.push_back(p[i].get<std::string>());
      }
    } else {
      throw Error(src + ".policies must be an array of names or a comma-separated string");
    }
  }
  if (j.contains("shard")) {
    const Json& s = j["shard"];
    if (s.is_string()) {
      parse_shard(s.get<std::string>(), c.shard_index, c.shard_count);
    } else {
      check_keys(s, {"index", "count"}, src + ".shard", "shard");
      c.shard_index = get_int(s, "index", src + ".shard");
      c.shard_count = get_int(s, "count", src + ".shard");
    }
  }
}

namespace {

// a setting's value as JSON (16, true, 0.5), else as a string (normalised)
Json setting_value(const std::string& text) {
  try {
    return Json::parse(text);
  } catch (const Json::exception&) {
    return text;
  }
}

}  // namespace

void apply_bench_flag(BenchConfig& c, const std::string& key, const std::string& text,
                      const std::string& flag) {
  const auto& row = bench_section("", flag).table->row(key, flag, "bench");
  // a string option takes the text as it is (a path such as "1.json" or "7"); a list is a
  // comma list ("2,4,6"), each item a value
  const bool text_kind = row.spec.kind == OptionKind::kText || row.spec.kind == OptionKind::kChoice;
  Json value = text_kind ? Json(text) : setting_value(text);
  if (row.spec.kind == OptionKind::kIntList) {
    value = Json::array();
    for (const std::string& item : split_commas(text)) value.push_back(setting_value(item));
  }
  // in its range here, so that the error names the flag the user typed
  const OptionValue v = option_value_from_json(row.spec, value, flag);
  row.spec.check(v, flag);
  row.set(c, v);
}

void apply_bench_setting(BenchConfig& c, const std::string& setting, const std::string& source) {
  const size_t eq = setting.find('=');
  if (eq == std::string::npos || eq == 0)
    throw Error(source + " \"" + setting +
                "\": expected section.key=value, e.g. belief.samples=16");
  const std::string path = setting.substr(0, eq), text = setting.substr(eq + 1);
  const size_t dot = path.find('.');
  const std::string section = dot == std::string::npos ? "" : path.substr(0, dot);
  const std::string key = dot == std::string::npos ? path : path.substr(dot + 1);
  const Json value = setting_value(text);
  Json j = Json::object();
  if (section.empty()) {
    j[key] = value;
  } else {
    (void)bench_section(section, source + " \"" + setting + "\"");
    j[section] = Json{{key, value}};
  }
  // errors name the setting: "--set belief.samples=0: belief.samples must be ..."
  try {
    apply_bench_config_json(c, j, "");
  } catch (const Error& e) {
    std::string what = e.what();
    if (what.rfind(": ", 0) == 0) what = what.substr(2);
    if (what.rfind(".", 0) == 0) what = what.substr(1);
    throw Error(source + " " + setting + ": " + what);
  }
}

void finalize_bench_config(BenchConfig& c) {
  // every option of every section in its range (a C++ caller may have set any): the horizons
  // before they are folded into the policies, the occluder counts before the scenes are drawn
  for (const BenchSection& s : bench_sections())
    s.table->validate(c, s.name.empty() ? "bench" : "bench." + s.name);
  for (int h : c.horizons) {
    const std::string name = "der" + std::to_string(h);
    if (std::find(c.policies.begin(), c.policies.end(), name) == c.policies.end())
      c.policies.push_back(name);
  }
  c.horizons.clear();
  if (c.policies.empty()) throw Error("bench: no policies");
  std::set<std::string> seen;
  OraclePerception probe;  // builds nothing until asked to predict
  for (std::string& p : c.policies) {
    p = canonical_policy_name(p, 1);
    // throws naming an unknown policy; the optimum is the harness's own (privileged/optimal.hpp)
    if (p != kOptimalName) (void)make_policy(p, probe);
    if (!seen.insert(p).second) throw Error("bench: policy " + p + " is listed twice");
  }
  if (c.occluders.empty()) throw Error("bench: no occluder counts");
  std::set<int> occ;
  for (int n : c.occluders)
    if (!occ.insert(n).second)
      throw Error("bench: occluder count " + std::to_string(n) + " is listed twice");
  if (c.shard_count < 1 || c.shard_index < 0 || c.shard_index >= c.shard_count)
    throw Error("bench: shard " + std::to_string(c.shard_index) + "/" +
                std::to_string(c.shard_count) + " must satisfy 0 <= i < n");
  validate_perception_error(c.perception_error, "bench.perception_error");
  if (c.belief_source == "simulator" && c.noise.enabled())
    throw Error("bench: belief.source \"simulator\" cannot be combined with sensor noise");
  if (c.der_prediction == "simulator" && c.noise.enabled())
    throw Error("bench: der.prediction \"simulator\" cannot be combined with sensor noise");
  // pose counts need the oracle's pose set, which the FCN and a degraded P_t do not have
  if (c.policy.history.values == HistoryOptions::Values::kPoseCounts &&
      (c.perception != "oracle" || c.perception_error.enabled()))
    throw Error(
        "bench: history.values \"pose_counts\" needs the exact oracle's target poses "
        "(perception \"oracle\", no perception_error)");
  if (c.policy.der.values == DerOptions::Values::kPoseCounts &&
      (c.perception != "oracle" || c.perception_error.enabled()))
    throw Error(
        "bench: der.values \"pose_counts\" needs the exact oracle's target poses "
        "(perception \"oracle\", no perception_error)");
}

Json bench_config_to_json(const BenchConfig& c) {
  Json out = options_to_json(*bench_section("", "bench").table, c);
  if (c.perception != "fcn") out.erase("fcn_model");
  out.erase("horizons");  // folded into the policies by finalize_bench_config
  out["version"] = LAXRAY_VERSION;
  out["policies"] = c.policies;
  out["shard"] = {{"index", c.shard_index}, {"count", c.shard_count}};
  // the sections their registry says are written (bench_options.hpp)
  for (const BenchSection& s : bench_sections())
    if (!s.name.empty() && s.written(c))
      out[s.name] = s.write ? s.write(c) : options_to_json(*s.table, c);
  return out;
}

}  // namespace laxray
