#pragma once
// Statistics of a bench run (paper Table I): per (policy, occluders) cells, the per-policy
// average row, DAR against every other policy on the same scenes (exact McNemar test), and the
// Markdown report. Everything here is a pure function of the rollout records, so a run, a
// resumed run and merged shards give the same bytes. Schema: bench/BENCH_SCHEMA.md.
#include <cstdint>
#include <string>
#include <vector>

#include "laxray/io/json_util.hpp"

namespace laxray {

// one rollout of a bench run (its deterministic summary; timing is kept apart)
struct RolloutRecord {
  std::string policy;
  int occluders = 0;
  int scene = 0;            // scene index k within its occluder count
  uint64_t scene_seed = 0;  // stream_key(base seed, {occluders, k})
  bool success = false;
  int steps = 0;                      // actions taken
  double final_visible_fraction = 0;  // of the target, after the last action
  std::string termination;            // "revealed", "budget", "no_action"
  std::string trace_hash;             // trace_hash() of the rollout (bench/rollout.hpp)
  // with perception errors: the mean IoU of its degraded P_t (RolloutResult::perception_iou);
  // -1 (and absent from the JSON) otherwise
  double perception_iou = -1;
};

Json rollout_record_to_json(const RolloutRecord& record);
// strict: every field required, errors name `path`
RolloutRecord rollout_record_from_json(const Json& json, const std::string& path);

struct Interval {
  double lo = 0, hi = 1;
};
constexpr double kZ95 = 1.959963984540054;  // the standard normal's 0.975 quantile

// Wilson score interval of a binomial proportion; [0, 1] when n = 0
Interval wilson_interval(long successes, long n, double z = kZ95);

// Exact two-sided McNemar test: b and c are the discordant pairs; p = P(|X - m/2| >= |b - m/2|)
// for X ~ Binomial(m = b + c, 1/2), i.e. min(1, 2 P(X <= min(b, c))); 1 when b + c = 0.
// Plain IEEE arithmetic (no libm) up to m = 1000, so it is the same on every machine.
double mcnemar_exact_p(long b, long c);

// mean and sample standard deviation (n - 1); std is 0 for one value, both 0 for none
struct MeanStd {
  double mean = 0, std = 0;
  long n = 0;
};
MeanStd mean_std(const std::vector<double>& values);

// the summary blocks of a bench result
struct BenchSummary {
  Json cells;    // one per (policy, occluders), policies then occluders in config order
  Json average;  // one per policy
  Json paired;   // reference policy against every other policy
};
// `policies` and `occluders` in config order; records of other policies/counts are an error
BenchSummary summarize_rollouts(const std::vector<std::string>& policies,
                                const std::vector<int>& occluders,
                                const std::vector<RolloutRecord>& records);

// "scan" -> "Scan", "gupta" -> "Gupta-2013", "mdar" -> "M-DAR", "dar" -> "DAR", "der2" -> "DER-2"
std::string policy_display_name(const std::string& policy);

// Markdown report of a bench result JSON (config, cells, average, paired, timing): Table I
// layout (a Succ. row with the Wilson 95% CI, Step Avg and Step Std per occluder count, then
// the Avg rows), then the paired McNemar table and one line of timing
std::string bench_markdown(const Json& result);

}  // namespace laxray
