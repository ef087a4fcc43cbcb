// Statistics of bench runs and the Markdown report (bench_stats.hpp).
#include "laxray/bench/bench_stats.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "laxray/base/error.hpp"
#include "laxray/bench/bench.hpp"
#include "laxray/bench/machine_context.hpp"

namespace laxray {

Json rollout_record_to_json(const RolloutRecord& r) {
  Json j{{"policy", r.policy},
         {"occluders", r.occluders},
         {"scene", r.scene},
         {"scene_seed", r.scene_seed},
         {"success", r.success},
         {"steps", r.steps},
         {"final_visible_fraction", r.final_visible_fraction},
         {"termination", r.termination},
         {"trace_hash", r.trace_hash}};
  if (r.perception_iou >= 0) j["perception_iou"] = r.perception_iou;
  return j;
}

RolloutRecord rollout_record_from_json(const Json& j, const std::string& path) {
  // every field as rollout_record_to_json writes it: a record reads back to the same JSON
  static const std::set<std::string> keys = {"policy",
                                             "occluders",
                                             "scene",
                                             "scene_seed",
                                             "success",
                                             "steps",
                                             "final_visible_fraction",
                                             "termination",
                                             "trace_hash",
                                             "perception_iou"};
  check_keys(j, keys, path);
  auto fraction = [&](const char* key) {
    const double f = get_number(j, key, path);
    if (!(f >= 0 && f <= 1)) throw Error(path + "." + key + " must be in [0, 1]");
    return f;
  };
  auto count = [&](const char* key) {
    const int n = get_int(j, key, path);
    if (n < 0) throw Error(path + "." + key + " must be >= 0");
    return n;
  };
  RolloutRecord r;
  r.policy = get_string(j, "policy", path);
  r.occluders = count("occluders");
  r.scene = count("scene");
  const Json& seed = require_key(j, "scene_seed", path);
  if (!seed.is_number_unsigned() && !(seed.is_number_integer() && seed.get<int64_t>() >= 0))
    throw Error(path + ".scene_seed must be a non-negative integer");
  r.scene_seed = seed.get<uint64_t>();
  const Json& success = require_key(j, "success", path);
  if (!success.is_boolean()) throw Error(path + ".success must be true or false");
  r.success = success.get<bool>();
  r.steps = count("steps");
  r.final_visible_fraction = fraction("final_visible_fraction");
  r.termination = get_string(j, "termination", path);
  r.trace_hash = get_string(j, "trace_hash", path);
  if (j.contains("perception_iou")) r.perception_iou = fraction("perception_iou");
  return r;
}

Interval wilson_interval(long k, long n, double z) {
  if (n <= 0) return {0, 1};
  if (k < 0 || k > n) throw Error("wilson_interval: successes must be in [0, n]");
  const double nn = static_cast<double>(n);
  const double p = static_cast<double>(k) / nn;
  const double z2 = z * z;
  const double denom = 1 + z2 / nn;
  const double center = (p + z2 / (2 * nn)) / denom;
  const double half = z / denom * std::sqrt(p * (1 - p) / nn + z2 / (4 * nn * nn));
  Interval ci{center - half, center + half};
  // exact at the ends (rounding can leave -1e-17 or 1 + 1e-16)
  if (k == 0 || ci.lo < 0) ci.lo = 0;
  if (k == n || ci.hi > 1) ci.hi = 1;
  return ci;
}

double mcnemar_exact_p(long b, long c) {
  if (b < 0 || c < 0) throw Error("mcnemar_exact_p: counts must be >= 0");
  const long m = b + c;
  if (m == 0) return 1.0;
  const long lo = b < c ? b : c;
  double tail = 0;
  if (m <= 1000) {
    // binomial coefficients stay below 2^1000 < DBL_MAX; scaling by 2^-m is exact
    double coef = 1;  // C(m, 0)
    for (long i = 0; i <= lo; ++i) {
      tail += coef;
      coef = coef * static_cast<double>(m - i) / static_cast<double>(i + 1);
    }
    tail = std::ldexp(tail, static_cast<int>(-m));
  } else {
    double log_coef = 0;
    const double log_half = m * std::log(0.5);
    for (long i = 0; i <= lo; ++i) {
      tail += std::exp(log_coef + log_half);
      log_coef += std::log(static_cast<double>(m - i)) - std::log(static_cast<double>(i + 1));
    }
  }
  const double p = 2 * tail;
  return p > 1 ? 1.0 : p;
}

MeanStd mean_std(const std::vector<double>& v) {
  MeanStd s;
  s.n = static_cast<long>(v.size());
  if (v.empty()) return s;
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  if (v.size() < 2) return s;
  double ss = 0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.std = std::sqrt(ss / static_cast<double>(v.size() - 1));
  return s;
}

namespace {

Json ci_json(const Interval& ci) {
  return Json::array({ci.lo, ci.hi});
}

// records grouped by (policy index, occluders index), each group in scene order
struct Grouped {
  std::vector<std::vector<const RolloutRecord*>> cells;  // (policies x occluders)
  size_t n_occ = 0;
  const std::vector<const RolloutRecord*>& at(size_t p, size_t o) const {
    return cells[p * n_occ + o];
  }
};

Grouped group_records(const std::vector<std::string>& policies, const std::vector<int>& occluders,
                      const std::vector<RolloutRecord>& records) {
  std::map<std::string, size_t> pi;
  for (size_t i = 0; i < policies.size(); ++i) pi[policies[i]] = i;
  std::map<int, size_t> oi;
  for (size_t i = 0; i < occluders.size(); ++i) oi[occluders[i]] = i;
  Grouped g;
  g.n_occ = occluders.size();
  g.cells.resize(policies.size() * occluders.size());
  for (const RolloutRecord& r : records) {
    auto p = pi.find(r.policy);
    auto o = oi.find(r.occluders);
    if (p == pi.end() || o == oi.end())
      throw Error("bench summary: rollout of policy " + r.policy + " with " +
                  std::to_string(r.occluders) + " occluders is not in the configuration");
    g.cells[p->second * g.n_occ + o->second].push_back(&r);
  }
  for (auto& cell : g.cells)
    std::stable_sort(cell.begin(), cell.end(), [](const RolloutRecord* a, const RolloutRecord* b) {
      return a->scene < b->scene;
    });
  return g;
}

Json cell_json(const std::string& policy, int occluders,
               const std::vector<const RolloutRecord*>& rs) {
  std::vector<double> steps_ok, steps_all, visible;
  std::map<std::string, long> terminations;
  long k = 0;
  for (const RolloutRecord* r : rs) {
    steps_all.push_back(r->steps);
    visible.push_back(r->final_visible_fraction);
    terminations[r->termination] += 1;
    if (r->success) {
      ++k;
      steps_ok.push_back(r->steps);
    }
  }
  const long n = static_cast<long>(rs.size());
  const MeanStd ok = mean_std(steps_ok), all = mean_std(steps_all), vis = mean_std(visible);
  Json term = Json::object();
  for (auto& [name, count] : terminations) term[name] = count;
  return Json{{"policy", policy},
              {"occluders", occluders},
              {"n", n},
              {"successes", k},
              {"success_rate", n > 0 ? static_cast<double>(k) / n : 0.0},
              {"success_ci95", ci_json(wilson_interval(k, n))},
              {"steps_mean", ok.n > 0 ? Json(ok.mean) : Json()},
              {"steps_std", ok.n > 1 ? Json(ok.std) : Json()},
              {"steps_mean_all", all.n > 0 ? Json(all.mean) : Json()},
              {"steps_std_all", all.n > 1 ? Json(all.std) : Json()},
              {"final_visible_mean", vis.n > 0 ? Json(vis.mean) : Json()},
              {"terminations", term}};
}

struct PairCounts {
  long pairs = 0, b = 0, c = 0, both = 0, neither = 0;
  void add(bool ref, bool other) {
    ++pairs;
    (ref ? (other ? both : b) : (other ? c : neither)) += 1;
  }
  Json json() const {
    Json j{{"pairs", pairs}, {"b", b}, {"c", c}, {"p_value", mcnemar_exact_p(b, c)}};
    j["both_succeeded"] = both;
    j["both_failed"] = neither;
    return j;
  }
};

}  // namespace

BenchSummary summarize_rollouts(const std::vector<std::string>& policies,
                                const std::vector<int>& occluders,
                                const std::vector<RolloutRecord>& records) {
  const Grouped g = group_records(policies, occluders, records);
  BenchSummary s;
  s.cells = Json::array();
  s.average = Json::array();
  for (size_t p = 0; p < policies.size(); ++p) {
    long n = 0, k = 0, cells_with_n = 0, cells_with_ok = 0;
    double rate_sum = 0, steps_sum = 0;
    std::vector<double> ok_steps, all_steps;
    for (size_t o = 0; o < occluders.size(); ++o) {
      const Json c = cell_json(policies[p], occluders[o], g.at(p, o));
      const long cn = c["n"].get<long>();
      n += cn;
      k += c["successes"].get<long>();
      if (cn > 0) {
        ++cells_with_n;
        rate_sum += c["success_rate"].get<double>();
      }
      if (!c["steps_mean"].is_null()) {
        ++cells_with_ok;
        steps_sum += c["steps_mean"].get<double>();
      }
      for (const RolloutRecord* r : g.at(p, o)) {
        all_steps.push_back(r->steps);
        if (r->success) ok_steps.push_back(r->steps);
      }
      s.cells.push_back(c);
    }
    const MeanStd ok = mean_std(ok_steps), all = mean_std(all_steps);
    s.average.push_back(
        Json{{"policy", policies[p]},
             {"n", n},
             {"successes", k},
             {"success_rate", cells_with_n > 0 ? rate_sum / cells_with_n : 0.0},
             {"success_rate_pooled", n > 0 ? static_cast<double>(k) / n : 0.0},
             {"success_ci95", ci_json(wilson_interval(k, n))},
             {"steps_mean", cells_with_ok > 0 ? Json(steps_sum / cells_with_ok) : Json()},
             {"steps_mean_pooled", ok.n > 0 ? Json(ok.mean) : Json()},
             {"steps_mean_all", all.n > 0 ? Json(all.mean) : Json()}});
  }

  // paired: the reference (DAR, else the first policy) against every other, scene by scene
  size_t ref = 0;
  for (size_t p = 0; p < policies.size(); ++p)
    if (policies[p] == "dar") ref = p;
  s.paired =
      Json{{"reference", policies.empty() ? "" : policies[ref]}, {"comparisons", Json::array()}};
  for (size_t p = 0; p < policies.size(); ++p) {
    if (p == ref) continue;
    PairCounts total;
    Json by = Json::array();
    for (size_t o = 0; o < occluders.size(); ++o) {
      std::map<int, bool> ref_success;
      for (const RolloutRecord* r : g.at(ref, o)) ref_success[r->scene] = r->success;
      PairCounts cell;
      for (const RolloutRecord* r : g.at(p, o)) {
        auto it = ref_success.find(r->scene);
        if (it == ref_success.end()) continue;
        cell.add(it->second, r->success);
        total.add(it->second, r->success);
      }
      Json cj = cell.json();
      cj["occluders"] = occluders[o];
      by.push_back(cj);
    }
    Json cmp = total.json();
    cmp["policy"] = policies[p];
    cmp["by_occluders"] = by;
    s.paired["comparisons"].push_back(cmp);
  }
  return s;
}

std::string policy_display_name(const std::string& p) {
  if (p == "scan") return "Scan";
  if (p == "gupta") return "Gupta-2013";
  if (p == "mdar") return "M-DAR";
  if (p == "dar") return "DAR";
  if (p.size() > 3 && p.compare(0, 3, "der") == 0) return "DER-" + p.substr(3);
  return p;
}

namespace {

std::string fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}
std::string fmt_steps(const Json& v) {
  return v.is_null() ? "–" : fmt("%.2f", v.get<double>());
}
std::string fmt_rate(const Json& cell, const char* percent_format) {
  const Json& ci = cell["success_ci95"];
  return fmt(percent_format, 100 * cell["success_rate"].get<double>()) + " [" +
         fmt("%.0f", 100 * ci[0].get<double>()) + ", " + fmt("%.0f", 100 * ci[1].get<double>()) +
         "]";
}
std::string join_ints(const Json& a) {
  std::string s;
  for (const Json& v : a) s += (s.empty() ? "" : ", ") + std::to_string(v.get<long>());
  return s;
}

// the paired McNemar table (none without comparisons)
std::string paired_markdown(const Json& paired, const Json& occluders) {
  std::string md;
  if (!paired.at("comparisons").empty()) {
    const std::string ref = policy_display_name(paired.at("reference").get<std::string>());
    md += "\n### Paired: " + ref + " against each policy on the same scenes (exact McNemar)\n\n";
    md += "b: " + ref + " succeeded and the other failed; c: the reverse; p: two-sided.\n\n";
    md += "| " + ref + " vs. | b | c | p |";
    for (size_t o = 0; o < occluders.size(); ++o)
      md += " " + std::to_string(occluders[o].get<long>()) + " occl.: b/c (p) |";
    md += "\n|---|---:|---:|---:|";
    for (size_t o = 0; o < occluders.size(); ++o) md += "---:|";
    md += "\n";
    for (const Json& c : paired.at("comparisons")) {
      md += "| " + policy_display_name(c.at("policy").get<std::string>()) + " | " +
            std::to_string(c.at("b").get<long>()) + " | " + std::to_string(c.at("c").get<long>()) +
            " | " + fmt("%.3g", c.at("p_value").get<double>()) + " |";
      for (const Json& b : c.at("by_occluders"))
        md += " " + std::to_string(b.at("b").get<long>()) + "/" +
              std::to_string(b.at("c").get<long>()) + " (" +
              fmt("%.2g", b.at("p_value").get<double>()) + ") |";
      md += "\n";
    }
  }

  return md;
}

// the timing line of a run or of merged shards
std::string timing_markdown(const Json& t) {
  std::string md;
  if (t.contains("wall_seconds") && t.contains("rollouts_per_second")) {
    md += "\nTiming: " + std::to_string(t.value("rollouts_run", 0L)) + " rollouts in " +
          fmt("%.1f", t["wall_seconds"].get<double>()) + " s on " +
          std::to_string(t.value("threads", 0L)) + " thread(s), " +
          fmt("%.1f", t["rollouts_per_second"].get<double>()) + " rollouts/s" +
          (t.contains("machine") ? ", on " + machine_line(t["machine"]) : std::string()) + ".\n";
  } else if (t.contains("shards")) {
    // the shards' machines, each named once
    std::vector<std::string> machines;
    for (const Json& s : t["shards"]) {
      const Json m = s.value("timing", Json::object()).value("machine", Json());
      if (m.is_null()) continue;
      const std::string line = machine_line(m);
      if (std::find(machines.begin(), machines.end(), line) == machines.end())
        machines.push_back(line);
    }
    std::string on;
    for (size_t i = 0; i < machines.size(); ++i) on += (i ? "; " : ", on ") + machines[i];
    md += "\nTiming: merged from " + std::to_string(t["shards"].size()) + " shards, " +
          fmt("%.1f", t.value("wall_seconds_sum", 0.0)) + " s of shard wall time in all" + on +
          ".\n";
  }
  return md;
}

}  // namespace

// the mean recorded perception IoU per policy and occluder count (none when no rollout has
// one: the exact oracle's own runs)
std::string perception_iou_markdown(const Json& result, const std::vector<std::string>& policies,
                                    const Json& occluders) {
  std::map<std::pair<std::string, long>, std::pair<double, int>> sums;
  for (const Json& r : result.value("rollouts", Json::array()))
    if (r.contains("perception_iou")) {
      auto& s = sums[{r.at("policy").get<std::string>(), r.at("occluders").get<long>()}];
      s.first += r.at("perception_iou").get<double>();
      ++s.second;
    }
  if (sums.empty()) return "";
  std::string md =
      "\n### Perception quality: the paper's IoU of the policy's P_t against the exact oracle's\n\n"
      "Mean over rollouts of each rollout's mean over its observations (`perception_iou`).\n\n"
      "| Occluders |";
  for (const std::string& p : policies) md += " " + policy_display_name(p) + " |";
  md += "\n|---|";
  for (size_t i = 0; i < policies.size(); ++i) md += "---:|";
  md += "\n";
  for (const Json& o : occluders) {
    md += "| " + std::to_string(o.get<long>()) + " |";
    for (const std::string& p : policies) {
      const auto it = sums.find({p, o.get<long>()});
      md += " " +
            (it == sums.end() ? std::string("—")
                              : fmt("%.3f", it->second.first / it->second.second)) +
            " |";
    }
    md += "\n";
  }
  return md;
}

std::string bench_markdown(const Json& result) {
  const Json& config = result.at("config");
  std::vector<std::string> policies;
  for (const Json& p : config.at("policies")) policies.push_back(p.get<std::string>());
  const Json& occluders = config.at("occluders");
  const Json& cells = result.at("cells");
  const Json& average = result.at("average");
  const size_t n_occ = occluders.size();

  std::string md;
  md += "## Table I (laxray " + config.at("version").get<std::string>() + ")\n\n";
  md += std::to_string(policies.size()) + " policies × {" + join_ints(occluders) +
        "} occluders × " + std::to_string(config.at("scenes").get<long>()) + " scenes, seed " +
        std::to_string(config.at("seed").get<uint64_t>()) + ", " +
        config.at("perception").get<std::string>() + " perception; success: ≥ " +
        fmt("%.0f", 100 * config.at("reveal").get<double>()) + "% of the target visible within " +
        std::to_string(config.at("max_actions").get<long>()) + " actions";
  const Json& shard = config.at("shard");
  if (shard.at("count").get<long>() > 1)
    md += " (shard " + std::to_string(shard.at("index").get<long>()) + "/" +
          std::to_string(shard.at("count").get<long>()) + ")";
  if (!result.value("complete", true)) md += " — INCOMPLETE (checkpoint)";
  md += ". Succ. [Wilson 95% CI]; steps over successful rollouts.\n\n";

  md += "| Occluders | |";
  for (const std::string& p : policies) md += " " + policy_display_name(p) + " |";
  md += "\n|---|---|";
  for (size_t i = 0; i < policies.size(); ++i) md += "---:|";
  md += "\n";
  for (size_t o = 0; o < n_occ; ++o) {
    const std::string label = std::to_string(occluders[o].get<long>());
    const char* rows[3] = {"Succ.", "Step Avg", "Step Std"};
    for (int row = 0; row < 3; ++row) {
      md += "| " + std::string(row == 0 ? label : "") + " | " + rows[row] + " |";
      for (size_t p = 0; p < policies.size(); ++p) {
        const Json& c = cells.at(p * n_occ + o);
        md += " " +
              (row == 0 ? fmt_rate(c, "%.0f%%")
                        : fmt_steps(c[row == 1 ? "steps_mean" : "steps_std"])) +
              " |";
      }
      md += "\n";
    }
  }
  md += "| Avg | Succ. |";
  for (size_t p = 0; p < policies.size(); ++p) md += " " + fmt_rate(average.at(p), "%.1f%%") + " |";
  md += "\n| | Step Avg |";
  for (size_t p = 0; p < policies.size(); ++p)
    md += " " + fmt_steps(average.at(p)["steps_mean"]) + " |";
  md += "\n";

  md += paired_markdown(result.at("paired"), occluders);
  md += perception_iou_markdown(result, policies, occluders);
  md += timing_markdown(result.value("timing", Json::object()));
  return md;
}

}  // namespace laxray
