// Bench statistics against hand-computed values: Wilson score intervals, the exact McNemar test,
// cells (steps over successful rollouts, sample std), the Avg row, paired counts, Markdown.
#include <catch2/catch.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "laxray/base/error.hpp"
#include "laxray/bench/bench_stats.hpp"

using namespace laxray;

namespace {

inline Approx near(double v) {
  return Approx(v).epsilon(1e-12);
}

RolloutRecord rec(const std::string& policy, int occluders, int scene, bool success, int steps) {
  RolloutRecord r;
  r.policy = policy;
  r.occluders = occluders;
  r.scene = scene;
  r.scene_seed = 1000u + static_cast<uint64_t>(occluders * 100 + scene);
  r.success = success;
  r.steps = steps;
  r.final_visible_fraction = success ? 1.0 : 0.25;
  r.termination = success ? "revealed" : "budget";
  r.trace_hash = "0123456789abcdef";
  return r;
}

}  // namespace

TEST_CASE("Wilson score interval: hand-computed values", "[bench][stats]") {
  // 45/50, z = 1.96: p = 0.9, z^2/n = 0.0768292, centre = (0.9 + 0.0384146) / 1.0768292
  // = 0.8714609, half = 1.96 / 1.0768292 * sqrt(0.0018 + 0.0003841) = 0.0850633
  const Interval a = wilson_interval(45, 50);
  CHECK(a.lo == Approx(0.7863977).epsilon(1e-6));
  CHECK(a.hi == Approx(0.9565242).epsilon(1e-6));
  CHECK(a.lo == near(0.7863976856252035));
  CHECK(a.hi == near(0.9565242350681096));
  // the ends: 0/n -> [0, z^2 / (n + z^2)], n/n -> [n / (n + z^2), 1]
  const double z2 = kZ95 * kZ95;
  const Interval zero = wilson_interval(0, 10), all = wilson_interval(10, 10);
  CHECK(zero.lo == 0.0);
  CHECK(zero.hi == near(z2 / (10 + z2)));
  CHECK(all.lo == near(10 / (10 + z2)));
  CHECK(all.hi == 1.0);
  // 1/2 is symmetric about 1/2
  const Interval half = wilson_interval(1, 2);
  CHECK(half.lo + half.hi == near(1.0));
  // no data: the whole unit interval
  const Interval none = wilson_interval(0, 0);
  CHECK(none.lo == 0.0);
  CHECK(none.hi == 1.0);
  CHECK_THROWS_AS(wilson_interval(3, 2), Error);
}

TEST_CASE("exact McNemar test: hand-computed values", "[bench][stats]") {
  // b = 8, c = 2: 2 * (C(10,0) + C(10,1) + C(10,2)) / 2^10 = 2 * 56 / 1024
  CHECK(mcnemar_exact_p(8, 2) == 0.109375);
  CHECK(mcnemar_exact_p(2, 8) == 0.109375);
  CHECK(mcnemar_exact_p(10, 0) == 2.0 / 1024);  // 0.001953125
  CHECK(mcnemar_exact_p(0, 1) == 1.0);          // 2 * 1/2
  CHECK(mcnemar_exact_p(5, 5) == 1.0);          // capped at 1
  CHECK(mcnemar_exact_p(0, 0) == 1.0);          // no discordant pairs
  CHECK(mcnemar_exact_p(3, 7) == 0.34375);      // 2 * (1 + 10 + 45 + 120) / 1024
  // 40 vs 60: 2 * P(X <= 40), X ~ Bin(100, 1/2)
  CHECK(mcnemar_exact_p(40, 60) == near(0.05688793364098079));
  // beyond the exact range the log-space sum agrees with a tiny p
  CHECK(mcnemar_exact_p(600, 600) == Approx(1.0));
  CHECK(mcnemar_exact_p(450, 650) < 1e-8);
  CHECK_THROWS_AS(mcnemar_exact_p(-1, 2), Error);
}

TEST_CASE("mean and sample standard deviation", "[bench][stats]") {
  const MeanStd s = mean_std({1, 2, 3, 6});
  CHECK(s.n == 4);
  CHECK(s.mean == 3.0);
  CHECK(s.std == near(std::sqrt(14.0 / 3)));  // squares 4 + 1 + 0 + 9 over n - 1 = 3
  CHECK(mean_std({}).n == 0);
  CHECK(mean_std({5}).std == 0.0);
}

TEST_CASE("cells, Avg row and paired counts from rollout records", "[bench][stats]") {
  // dar: 2 occluders 3/3 (steps 1, 2, 3), 4 occluders 1/3 (steps 2; failures at 10)
  // scan: 2 occluders 2/3 (steps 1, 1; fails scene 2), 4 occluders 2/3 (fails scene 0)
  std::vector<RolloutRecord> r = {
      rec("scan", 2, 0, true, 1),   rec("scan", 2, 1, true, 1),  rec("scan", 2, 2, false, 10),
      rec("scan", 4, 0, false, 10), rec("scan", 4, 1, true, 3),  rec("scan", 4, 2, true, 5),
      rec("dar", 2, 2, true, 3),    rec("dar", 2, 0, true, 1),   rec("dar", 2, 1, true, 2),
      rec("dar", 4, 0, true, 2),    rec("dar", 4, 1, false, 10), rec("dar", 4, 2, false, 10)};
  const BenchSummary s = summarize_rollouts({"scan", "dar"}, {2, 4}, r);
  REQUIRE(s.cells.size() == 4);
  const Json& dar2 = s.cells[2];
  CHECK(dar2["policy"] == "dar");
  CHECK(dar2["occluders"] == 2);
  CHECK(dar2["n"] == 3);
  CHECK(dar2["success_rate"].get<double>() == 1.0);
  CHECK(dar2["steps_mean"].get<double>() == 2.0);
  CHECK(dar2["steps_std"].get<double>() == 1.0);
  const Json& dar4 = s.cells[3];
  CHECK(dar4["success_rate"].get<double>() == near(1.0 / 3));
  CHECK(dar4["steps_mean"].get<double>() == 2.0);
  CHECK(dar4["steps_std"].is_null());  // one success: no sample std
  CHECK(dar4["steps_mean_all"].get<double>() == near(22.0 / 3));
  CHECK(dar4["terminations"]["budget"] == 2);
  CHECK(dar4["success_ci95"][0].get<double>() == near(wilson_interval(1, 3).lo));

  // Avg row: mean over occluder counts, like the paper's
  const Json& avg = s.average[1];
  CHECK(avg["policy"] == "dar");
  CHECK(avg["success_rate"].get<double>() == near((1.0 + 1.0 / 3) / 2));
  CHECK(avg["steps_mean"].get<double>() == 2.0);                   // (2 + 2) / 2
  CHECK(avg["steps_mean_pooled"].get<double>() == near(8.0 / 4));  // 1 + 2 + 3 + 2
  CHECK(avg["successes"] == 4);
  CHECK(avg["n"] == 6);

  // paired: DAR is the reference; scene by scene
  CHECK(s.paired["reference"] == "dar");
  REQUIRE(s.paired["comparisons"].size() == 1);
  const Json& cmp = s.paired["comparisons"][0];
  CHECK(cmp["policy"] == "scan");
  CHECK(cmp["pairs"] == 6);
  // b: dar only = (2, scene 2), (4, scene 0); c: scan only = (4, 1), (4, 2)
  CHECK(cmp["b"] == 2);
  CHECK(cmp["c"] == 2);
  CHECK(cmp["both_succeeded"] == 2);
  CHECK(cmp["both_failed"] == 0);
  CHECK(cmp["p_value"].get<double>() == 1.0);
  CHECK(cmp["by_occluders"][0]["b"] == 1);
  CHECK(cmp["by_occluders"][0]["c"] == 0);
  CHECK(cmp["by_occluders"][1]["b"] == 1);
  CHECK(cmp["by_occluders"][1]["c"] == 2);

  // records outside the configuration are an error
  CHECK_THROWS_AS(summarize_rollouts({"dar"}, {2}, r), Error);
}

TEST_CASE("Markdown report in the Table I layout", "[bench][stats]") {
  std::vector<RolloutRecord> r = {rec("dar", 2, 0, true, 1), rec("dar", 2, 1, false, 10),
                                  rec("der2", 2, 0, true, 2), rec("der2", 2, 1, true, 4)};
  const BenchSummary s = summarize_rollouts({"dar", "der2"}, {2}, r);
  Json result{{"config",
               {{"version", "0.0.0"},
                {"policies", {"dar", "der2"}},
                {"occluders", {2}},
                {"scenes", 2},
                {"seed", 0},
                {"perception", "oracle"},
                {"reveal", 0.9},
                {"max_actions", 10},
                {"shard", {{"index", 0}, {"count", 1}}}}},
              {"cells", s.cells},
              {"average", s.average},
              {"paired", s.paired},
              {"timing", Json::object()}};
  const std::string md = bench_markdown(result);
  CHECK(md.find("| Occluders | | DAR | DER-2 |") != std::string::npos);
  CHECK(md.find("| 2 | Succ. | 50% [") != std::string::npos);
  CHECK(md.find("|  | Step Avg | 1.00 | 3.00 |") != std::string::npos);
  CHECK(md.find("|  | Step Std | – | 1.41 |") != std::string::npos);
  CHECK(md.find("| Avg | Succ. | 50.0% [") != std::string::npos);
  CHECK(md.find("| DER-2 | 0 | 1 | 1 |") != std::string::npos);
  CHECK(policy_display_name("gupta") == "Gupta-2013");
  CHECK(policy_display_name("mdar") == "M-DAR");
  CHECK(policy_display_name("der3") == "DER-3");
}

TEST_CASE("rollout records round-trip through JSON", "[bench][stats]") {
  RolloutRecord a = rec("der1", 6, 7, true, 4);
  a.scene_seed = 0xfedcba9876543210ull;
  a.final_visible_fraction = 0.1 + 0.2;
  const RolloutRecord b =
      rollout_record_from_json(Json::parse(rollout_record_to_json(a).dump()), "r");
  CHECK(b.policy == a.policy);
  CHECK(b.scene_seed == a.scene_seed);
  CHECK(b.final_visible_fraction == a.final_visible_fraction);
  CHECK(b.trace_hash == a.trace_hash);
  Json bad = rollout_record_to_json(a);
  bad.erase("trace_hash");
  CHECK_THROWS_WITH(rollout_record_from_json(bad, "r"), Catch::Contains("trace_hash"));
}
