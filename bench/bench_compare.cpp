// The success-rate gate (bench_compare.hpp): input checks, pairing, the tests and the verdicts.
#include "laxray/bench/bench_compare.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "laxray/base/error.hpp"
#include "laxray/bench/bench.hpp"
#include "laxray/bench/bench_result.hpp"
#include "laxray/bench/machine_context.hpp"
#include "laxray/bench/paired_stats.hpp"

namespace laxray {

namespace {

// a checked input: its configuration and its rollouts, each (policy, occluders, scene) once
struct CompareInput {
  std::string source;
  BenchConfig config;
  Json config_json;  // canonical (bench_config_to_json)
  Json machine;      // timing.machine, or null
  std::vector<RolloutRecord> rollouts;
};

CompareInput check_input(const Json& result, const std::string& src) {
  if (!result.is_object()) throw Error(src + ": not a bench result (not a JSON object)");
  if (!result.contains("format"))
    throw Error(src + ": not a bench result (no \"format\"; expected " + kBenchFormat + ")");
  if (result["format"] != kBenchFormat)
    throw Error(src + ": format " + result["format"].dump() + " is not " + kBenchFormat +
                " (another schema version)");
  if (result.contains("complete") && result["complete"] == false)
    throw Error(src + " is an unfinished checkpoint (complete: false); finish it with laxray " +
                "bench --resume -o " + src);
  CompareInput in;
  in.source = src;
  in.config = bench_config_from_result(result, src);
  if (in.config.shard_count > 1)
    throw Error(src + " is shard " + std::to_string(in.config.shard_index) + "/" +
                std::to_string(in.config.shard_count) +
                " of a sharded run; merge the shards first (laxray merge)");
  in.config_json = bench_config_to_json(in.config);
  in.rollouts = bench_rollouts_from_result(result, src);
  if (in.rollouts.empty()) throw Error(src + " has no rollouts");
  check_protocol_size(in.config, in.rollouts.size(), src);
  // every rollout of the protocol exactly once, on the protocol's scene
  const std::vector<BenchTask> tasks = bench_tasks(in.config);
  const std::map<BenchTaskKey, size_t> index = bench_task_index(in.config, tasks);
  std::vector<char> seen(tasks.size(), 0);
  for (const RolloutRecord& r : in.rollouts) {
    const BenchTaskKey key{r.policy, r.occluders, r.scene};
    auto it = index.find(key);
    if (it == index.end())
      throw Error(src + ": " + describe_rollout(key) + " is not part of its protocol");
    if (seen[it->second]++) throw Error(src + ": " + describe_rollout(key) + " appears twice");
    if (r.scene_seed != tasks[it->second].scene_seed)
      throw Error(src + ": " + describe_rollout(key) +
                  " has another scene seed than its protocol's");
  }
  const long missing = std::count(seen.begin(), seen.end(), 0);
  if (missing > 0) {
    const size_t i = static_cast<size_t>(std::find(seen.begin(), seen.end(), 0) - seen.begin());
    throw Error(
        src + ": " + std::to_string(missing) + " of " + std::to_string(tasks.size()) +
        " rollouts are missing, e.g. " +
        describe_rollout({in.config.policies[tasks[i].policy],
                          in.config.occluders[static_cast<size_t>(tasks[i].occluders_index)],
                          tasks[i].scene}) +
        " (a merge of incomplete shards?)");
  }
  const Json timing = result.value("timing", Json::object());
  in.machine = timing.is_object() ? timing.value("machine", Json()) : Json();
  return in;
}

// leaves of a JSON object by dotted path (arrays are leaves)
void flatten(const Json& j, const std::string& prefix, std::map<std::string, Json>& out) {
  if (j.is_object() && !j.empty()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      flatten(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), out);
  } else {
    out[prefix] = j;
  }
}

// the keys that define the scenes and the task: they must agree for rollouts to pair
bool is_task_key(const std::string& key) {
  for (const char* k : {"generator", "seed", "scenes", "occluders", "reveal", "max_actions"}) {
    const std::string s = k;
    if (key == s || key.rfind(s + ".", 0) == 0) return true;
  }
  return false;
}

// the keys of `a` and `b` whose values differ, as {key, baseline, candidate}
Json differing(const std::map<std::string, Json>& a, const std::map<std::string, Json>& b,
               bool (*keep)(const std::string&)) {
  std::set<std::string> keys;
  for (auto& [k, v] : a) keys.insert(k);
  for (auto& [k, v] : b) keys.insert(k);
  Json out = Json::array();
  for (const std::string& k : keys) {
    if (!keep(k)) continue;
    const Json va = a.count(k) ? a.at(k) : Json(), vb = b.count(k) ? b.at(k) : Json();
    if (va != vb) out.push_back(Json{{"key", k}, {"baseline", va}, {"candidate", vb}});
  }
  return out;
}

Json task_config(const Json& config) {
  Json c = config;
  // the occluder counts are a set: their order does not change a scene
  std::vector<int> occ = c.at("occluders").get<std::vector<int>>();
  std::sort(occ.begin(), occ.end());
  c["occluders"] = occ;
  return c;
}

using Pair = std::pair<const RolloutRecord*, const RolloutRecord*>;  // (baseline, candidate)

// the tests of one group of pairs (a cell or a policy's cells together)
Json paired_block(const std::vector<Pair>& pairs, double z) {
  long a = 0, b = 0, c = 0, d = 0;
  std::vector<double> base_steps, cand_steps;
  long more = 0, fewer = 0;
  for (const auto& [x, y] : pairs) {
    if (x->success && y->success) {
      ++a;
      base_steps.push_back(x->steps);
      cand_steps.push_back(y->steps);
      more += y->steps > x->steps;
      fewer += y->steps < x->steps;
    } else if (x->success) {
      ++b;
    } else if (y->success) {
      ++c;
    } else {
      ++d;
    }
  }
  const long n = a + b + c + d;
  const Interval ci = paired_difference_interval(a, b, c, d, z);
  const double diff = n > 0 ? 100.0 * static_cast<double>(c - b) / static_cast<double>(n) : 0.0;
  const MeanStd bs = mean_std(base_steps), cs = mean_std(cand_steps);
  Json steps{{"pairs", a},
             {"baseline_mean", a > 0 ? Json(bs.mean) : Json()},
             {"candidate_mean", a > 0 ? Json(cs.mean) : Json()},
             {"difference_mean", a > 0 ? Json(cs.mean - bs.mean) : Json()},
             {"more", more},
             {"fewer", fewer},
             {"p_value", mcnemar_exact_p(more, fewer)}};
  return Json{{"pairs", n},
              {"baseline_successes", a + b},
              {"candidate_successes", a + c},
              {"baseline_rate", n > 0 ? static_cast<double>(a + b) / static_cast<double>(n) : 0.0},
              {"candidate_rate", n > 0 ? static_cast<double>(a + c) / static_cast<double>(n) : 0.0},
              {"b", b},
              {"c", c},
              {"both_succeeded", a},
              {"both_failed", d},
              {"p_value", mcnemar_exact_p(b, c)},
              {"difference_points", diff},
              {"difference_ci", Json::array({100 * ci.lo, 100 * ci.hi})},
              {"drop_upper_points", -100 * ci.lo},
              {"steps", steps}};
}

const char* verdict_of(const Json& block, double p_holm, double alpha) {
  if (p_holm <= alpha && block["b"].get<long>() > block["c"].get<long>()) return "regressed";
  if (p_holm <= alpha && block["c"].get<long>() > block["b"].get<long>()) return "improved";
  return "no significant change";
}

std::string fixed(double x, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, x);
  return buf;
}

// a p-value for a sentence: 4 decimals, or 2 significant digits below 10^-4
std::string p_text(double p) {
  char buf[64];
  std::snprintf(buf, sizeof buf, p < 1e-4 ? "%.2g" : "%.4f", p);
  return buf;
}

}  // namespace

Json compare_bench_results(const Json& baseline, const std::string& base_src, const Json& candidate,
                           const std::string& cand_src, const CompareOptions& opt) {
  if (!(opt.alpha > 0 && opt.alpha < 1))
    throw Error("compare: --alpha must be in (0, 1) (got " + Json(opt.alpha).dump() + ")");
  if (!std::isfinite(opt.margin) || opt.margin > 100)
    throw Error("compare: --margin must be a number of points in [0, 100]");
  if (!(opt.power > 0 && opt.power < 1)) throw Error("compare: power must be in (0, 1)");
  if (!(opt.planned_drop_points > 0 && opt.planned_drop_points <= 100))
    throw Error("compare: the planned drop must be in (0, 100] points");
  const CompareInput base = check_input(baseline, base_src);
  const CompareInput cand = check_input(candidate, cand_src);

  // the same scenes and task, else nothing pairs: every differing key, both values
  std::map<std::string, Json> fb, fc;
  flatten(task_config(base.config_json), "", fb);
  flatten(task_config(cand.config_json), "", fc);
  const Json task_diff = differing(fb, fc, is_task_key);
  if (!task_diff.empty()) {
    std::string what;
    for (const Json& d : task_diff)
      what += (what.empty() ? "" : "; ") + d["key"].get<std::string>() + " " +
              d["baseline"].dump() + " vs " + d["candidate"].dump();
    throw Error("compare: " + base_src + " and " + cand_src +
                " are not the same scenes and task, so their rollouts do not pair: " + what);
  }
  // everything else that differs is the change under test (the shard is 0/1 in both)
  Json changes = differing(
      fb, fc, [](const std::string& k) { return !is_task_key(k) && k.rfind("shard", 0) != 0; });
  std::map<std::string, Json> mb, mc;
  if (base.machine.is_object()) flatten(base.machine, "machine", mb);
  if (cand.machine.is_object()) flatten(cand.machine, "machine", mc);
  for (const Json& d : differing(mb, mc, [](const std::string& k) { return k != "machine.date"; }))
    changes.push_back(d);

  // pair by (policy, occluders, scene seed); policies in the baseline's order
  std::map<std::tuple<std::string, int, uint64_t>, const RolloutRecord*> cand_by_key;
  for (const RolloutRecord& r : cand.rollouts)
    cand_by_key[{r.policy, r.occluders, r.scene_seed}] = &r;
  const std::vector<std::string>& bp = base.config.policies;
  const std::vector<std::string>& cp = cand.config.policies;
  std::vector<std::string> common, only_base, only_cand;
  for (const std::string& p : bp)
    (std::find(cp.begin(), cp.end(), p) != cp.end() ? common : only_base).push_back(p);
  for (const std::string& p : cp)
    if (std::find(bp.begin(), bp.end(), p) == bp.end()) only_cand.push_back(p);
  std::vector<int> occluders = base.config.occluders;

  const double z = normal_quantile(1 - opt.alpha / 2);
  Json policies = Json::array(), cells = Json::array();
  std::vector<double> policy_p, cell_p;
  for (const std::string& policy : common) {
    std::vector<Pair> all;
    for (int n : occluders) {
      std::vector<Pair> pairs;
      for (const RolloutRecord& r : base.rollouts) {
        if (r.policy != policy || r.occluders != n) continue;
        pairs.emplace_back(&r, cand_by_key.at({policy, n, r.scene_seed}));
      }
      Json cell = paired_block(pairs, z);
      cell["policy"] = policy;
      cell["occluders"] = n;
      cell_p.push_back(cell["p_value"].get<double>());
      cells.push_back(cell);
      all.insert(all.end(), pairs.begin(), pairs.end());
    }
    Json block = paired_block(all, z);
    block["policy"] = policy;
    block["cell_count"] = static_cast<long>(occluders.size());
    policy_p.push_back(block["p_value"].get<double>());
    policies.push_back(block);
  }

  // verdicts: Holm over the policies (the headline) and, apart, over the cells
  const std::vector<double> policy_holm = holm_adjust(policy_p), cell_holm = holm_adjust(cell_p);
  const double alpha_policy = opt.alpha / std::max<size_t>(1, common.size());
  const double alpha_cell = opt.alpha / std::max<size_t>(1, cell_p.size());
  const double planned = opt.planned_drop_points / 100;
  Json reasons = Json::array(), regressed_policies = Json::array();
  for (size_t i = 0; i < policies.size(); ++i) {
    Json& p = policies[i];
    p["p_holm"] = policy_holm[i];
    p["verdict"] = verdict_of(p, policy_holm[i], opt.alpha);
    const long n = p["pairs"].get<long>();
    const double psi = n > 0 ? static_cast<double>(p["b"].get<long>() + p["c"].get<long>()) / n : 0;
    const double mdd = min_detectable_drop(n, psi, alpha_policy, opt.power);
    const long pooled_pairs = pairs_for_drop(planned, psi, alpha_policy, opt.power);
    const long cell_pairs = pairs_for_drop(planned, psi, alpha_cell, opt.power);
    const long n_cells = p["cell_count"].get<long>();
    p["power"] = Json{{"power", opt.power},
                      {"alpha", alpha_policy},
                      {"discordance", psi},
                      {"min_detectable_drop_points", mdd < 0 ? Json() : Json(100 * mdd)},
                      {"planned_drop_points", opt.planned_drop_points},
                      {"scenes_per_cell",
                       pooled_pairs < 0 ? Json() : Json((pooled_pairs + n_cells - 1) / n_cells)},
                      {"scenes_per_cell_test", cell_pairs < 0 ? Json() : Json(cell_pairs)},
                      {"cell_alpha", alpha_cell}};
    const std::string name = p["policy"].get<std::string>();
    bool failed = false;
    if (p["verdict"] == "regressed") {
      failed = true;
      reasons.push_back(name + ": success fell " + fixed(-p["difference_points"].get<double>(), 1) +
                        " points (p = " + p_text(p["p_value"].get<double>()) + ", Holm " +
                        p_text(policy_holm[i]) + ")");
    }
    if (opt.margin >= 0) {
      const bool within = p["drop_upper_points"].get<double>() <= opt.margin;
      p["within_margin"] = within;
      if (!within) {
        failed = true;
        reasons.push_back(name + ": the drop may be up to " +
                          fixed(p["drop_upper_points"].get<double>(), 1) + " points, over the " +
                          "margin of " + fixed(opt.margin, 1));
      }
    }
    if (failed) regressed_policies.push_back(name);
  }
  for (size_t i = 0; i < cells.size(); ++i) {
    Json& c = cells[i];
    c["p_holm"] = cell_holm[i];
    c["verdict"] = verdict_of(c, cell_holm[i], opt.alpha);
    if (opt.gate_cells && c["verdict"] == "regressed") {
      const std::string name = c["policy"].get<std::string>();
      reasons.push_back(name + " at " + std::to_string(c["occluders"].get<int>()) +
                        " occluders: success fell " +
                        fixed(-c["difference_points"].get<double>(), 1) +
                        " points (Holm p = " + p_text(cell_holm[i]) + ")");
      if (std::find(regressed_policies.begin(), regressed_policies.end(), name) ==
          regressed_policies.end())
        regressed_policies.push_back(name);
    }
  }

  auto side = [](const CompareInput& in) {
    return Json{{"source", in.source},
                {"version", in.config_json.value("version", "")},
                {"machine", machine_line(in.machine)},
                {"rollouts", in.rollouts.size()}};
  };
  Json task = Json::object();
  for (const char* k : {"seed", "scenes", "occluders", "reveal", "max_actions"})
    task[k] = base.config_json.at(k);
  task["generator"] = base.config_json.at("generator");
  const bool regressed = !reasons.empty();
  return Json{{"format", kCompareFormat},
              {"alpha", opt.alpha},
              {"interval_level", 1 - opt.alpha},
              {"margin", opt.margin >= 0 ? Json(opt.margin) : Json()},
              {"gate_cells", opt.gate_cells},
              {"baseline", side(base)},
              {"candidate", side(cand)},
              {"task", task},
              {"changes", changes},
              {"unpaired", Json{{"policies_only_in_baseline", only_base},
                                {"policies_only_in_candidate", only_cand}}},
              {"policies", policies},
              {"cells", cells},
              {"regressed", regressed},
              {"regressed_policies", regressed_policies},
              {"reasons", reasons},
              {"verdict", regressed ? "regressed" : "no regression"}};
}

Json compare_bench_files(const std::string& baseline, const std::string& candidate,
                         const CompareOptions& options) {
  std::error_code ec;
  if (baseline == candidate || std::filesystem::equivalent(baseline, candidate, ec))
    throw Error("compare: " + baseline + " and " + candidate +
                " are the same file; compare a baseline with another run");
  return compare_bench_results(read_json_file(baseline), baseline, read_json_file(candidate),
                               candidate, options);
}

Json accept_regression(const Json& candidate, const Json& report, const std::string& reason) {
  if (reason.find_first_not_of(" \t\n") == std::string::npos)
    throw Error("compare: --accept-regression needs a reason");
  Json out = candidate;
  out["accepted_regression"] = Json{{"reason", reason},
                                    {"regressed", report.at("regressed_policies")},
                                    {"reasons", report.at("reasons")},
                                    {"baseline_version", report.at("baseline").at("version")}};
  return out;
}

}  // namespace laxray
