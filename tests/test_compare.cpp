// The success-rate gate (bench/bench_compare.hpp, bench/paired_stats.hpp): the statistics against
// hand-computed values, and compare on hand-made results (records written directly, no
// rollouts): planted regressions found, identical inputs passing, the margin, unpaired policies,
// the task check naming every differing key, and each bad input refused.
#include <catch2/catch.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "laxray/base/error.hpp"
#include "laxray/bench/bench.hpp"
#include "laxray/bench/bench_compare.hpp"
#include "laxray/bench/bench_result.hpp"
#include "laxray/bench/paired_stats.hpp"

using namespace laxray;

namespace {

// a complete result of `policies` x {2, 6} x `scenes`, every rollout solved in 2 pushes unless
// `fails(policy, occluders, scene)` says otherwise
template <class Fails>
Json result_with(const BenchConfig& c, Fails fails) {
  std::vector<RolloutRecord> records;
  for (const BenchTask& t : bench_tasks(c)) {
    RolloutRecord r;
    r.policy = c.policies[static_cast<size_t>(t.policy)];
    r.occluders = c.occluders[static_cast<size_t>(t.occluders_index)];
    r.scene = t.scene;
    r.scene_seed = t.scene_seed;
    r.success = !fails(r.policy, r.occluders, r.scene);
    r.steps = r.success ? 2 : 10;
    r.final_visible_fraction = r.success ? 0.95 : 0.3;
    r.termination = r.success ? "revealed" : "budget";
    r.trace_hash = "0123456789abcdef";
    records.push_back(r);
  }
  return bench_result_json(c, records, Json::object(), true);
}

BenchConfig small_config() {
  BenchConfig c;
  c.policies = {"dar", "mdar"};
  c.occluders = {2, 6};
  c.scenes = 30;
  finalize_bench_config(c);
  return c;
}

// baseline: every policy fails scenes 0-5 at 6 occluders
bool base_fails(const std::string&, int occ, int scene) {
  return occ == 6 && scene < 6;
}

std::string error_of(const Json& a, const Json& b, const CompareOptions& o = {}) {
  try {
    compare_bench_results(a, "base.json", b, "cand.json", o);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

const Json& policy_entry(const Json& report, const std::string& name) {
  for (const Json& p : report.at("policies"))
    if (p.at("policy") == name) return p;
  FAIL("no policy " << name << " in the report");
  throw;
}

}  // namespace

TEST_CASE("Bonett-Price paired interval: a hand-computed table", "[compare][stats]") {
  // a = 5, b = 3, c = 1, d = 1 (n = 10): b~ = 4 / 12, c~ = 2 / 12, centre -1/6;
  // half = 1.959964 sqrt((6 / 12 - 1 / 36) / 12) = 1.959964 x 0.1983729 = 0.3888040
  // -> [-0.5554706, 0.2221373]
  const Interval ci = paired_difference_interval(5, 3, 1, 1);
  CHECK(ci.lo == Approx(-0.5554706).epsilon(1e-6));
  CHECK(ci.hi == Approx(0.2221373).epsilon(1e-6));
  // no discordance: around 0, +-z sqrt(2 / (n + 2)) / (n + 2): n = 320 -> +-0.0086
  const Interval same = paired_difference_interval(240, 0, 0, 80);
  CHECK(same.lo == Approx(-kZ95 * std::sqrt(2.0) / 322).epsilon(1e-9));
  CHECK(same.hi == Approx(kZ95 * std::sqrt(2.0) / 322).epsilon(1e-9));
  // it depends on the discordant pairs and n only
  const Interval moved = paired_difference_interval(0, 0, 0, 320);
  CHECK(moved.lo == Approx(same.lo).epsilon(1e-12));
  // swapping the two runs mirrors the interval
  const Interval mirrored = paired_difference_interval(5, 1, 3, 1);
  CHECK(mirrored.lo == Approx(-ci.hi).epsilon(1e-12));
  CHECK(mirrored.hi == Approx(-ci.lo).epsilon(1e-12));
  // every pair lost: clamped into [-1, 1], below 0
  const Interval lost = paired_difference_interval(0, 20, 0, 0);
  CHECK(lost.lo >= -1.0);
  CHECK(lost.hi < 0.0);
  CHECK_THROWS_AS(paired_difference_interval(-1, 0, 0, 0), Error);
}

TEST_CASE("normal quantile and Holm's adjustment: known values", "[compare][stats]") {
  CHECK(normal_quantile(0.975) == Approx(kZ95).epsilon(1e-12));
  CHECK(normal_quantile(0.5) == Approx(0.0).margin(1e-12));
  CHECK(normal_quantile(0.05) == Approx(-1.6448536269514722).epsilon(1e-12));
  CHECK_THROWS_AS(normal_quantile(1.0), Error);
  // p = (0.01, 0.04, 0.03, 0.5): sorted 0.01 (x4 = 0.04), 0.03 (x3 = 0.09), 0.04 (x2 = 0.08 ->
  // running max 0.09), 0.5 (x1 = 0.5)
  const std::vector<double> h = holm_adjust({0.01, 0.04, 0.03, 0.5});
  CHECK(h[0] == Approx(0.04));
  CHECK(h[1] == Approx(0.09));
  CHECK(h[2] == Approx(0.09));
  CHECK(h[3] == Approx(0.5));
  CHECK(holm_adjust({0.6, 0.7})[1] == 1.0);  // capped at 1
  CHECK(holm_adjust({}).empty());
}

TEST_CASE("McNemar power: hand-computed cases", "[compare][stats]") {
  // 100 pairs, discordance 0.2, a 10-point drop: m = 20 discordant pairs, 3/4 of them losses.
  // Binomial(20, 1/2): 2 P(X <= 5) = 0.0414 <= 0.05 < 2 P(X <= 6) = 0.1153, so b >= 15 rejects;
  // P(Binomial(20, 0.75) >= 15) = 0.6171727
  CHECK(mcnemar_power(100, 0.2, 0.1, 0.05) == Approx(0.6171727).epsilon(1e-6));
  // no discordance observed: a drop needs as many discordant pairs, all losses. 20 pairs: a
  // drop of 0.3 is m = 6 losses, p = 2 / 64 = 0.031 <= 0.05 (found for sure); 0.25 is m = 5,
  // p = 2 / 32 = 0.0625 (never found). The smallest on the grid: m = lround(20 d) = 6 from
  // d = 0.275
  CHECK(mcnemar_power(20, 0.0, 0.3, 0.05) == 1.0);
  CHECK(mcnemar_power(20, 0.0, 0.25, 0.05) == 0.0);
  CHECK(min_detectable_drop(20, 0.0, 0.05, 0.8) == Approx(0.275));
  // 5 pairs can never reach p <= 0.05 (2 / 32 = 0.0625)
  CHECK(min_detectable_drop(5, 0.0, 0.05, 0.8) == -1.0);
  // the pairs needed: power at the answer reaches 0.8, and the power rises with the pairs
  const long n = pairs_for_drop(0.1, 0.2, 0.005, 0.8);
  CHECK(n > 100);
  CHECK(n < 2000);
  CHECK(mcnemar_power(n, 0.2, 0.1, 0.005) >= 0.8);
  CHECK(mcnemar_power(n / 2, 0.2, 0.1, 0.005) < 0.8);
  CHECK(mcnemar_power(4 * n, 0.2, 0.1, 0.005) > mcnemar_power(n, 0.2, 0.1, 0.005));
  CHECK_THROWS_AS(mcnemar_power(10, 0.2, 0.0, 0.05), Error);
  CHECK_THROWS_AS(mcnemar_power(10, 1.5, 0.1, 0.05), Error);
}

TEST_CASE("compare: identical results pass, a planted regression is caught", "[compare]") {
  const BenchConfig c = small_config();
  const Json base = result_with(c, base_fails);
  const Json same = compare_bench_results(base, "base.json", base, "again.json");
  CHECK(same.at("format") == kCompareFormat);
  CHECK(same.at("regressed") == false);
  CHECK(same.at("changes").empty());
  for (const Json& p : same.at("policies")) {
    CHECK(p.at("b") == 0);
    CHECK(p.at("c") == 0);
    CHECK(p.at("verdict") == "no significant change");
    CHECK(p.at("pairs") == 60);
  }
  // DAR loses scenes 10-21 at 2 occluders: 12 of 60 pairs, all losses
  const Json worse = result_with(c, [](const std::string& p, int occ, int scene) {
    return base_fails(p, occ, scene) || (p == "dar" && occ == 2 && scene >= 10 && scene < 22);
  });
  const Json r = compare_bench_results(base, "base.json", worse, "cand.json");
  CHECK(r.at("regressed") == true);
  CHECK(r.at("regressed_policies") == Json::array({"dar"}));
  const Json& dar = policy_entry(r, "dar");
  CHECK(dar.at("b") == 12);
  CHECK(dar.at("c") == 0);
  CHECK(dar.at("baseline_successes") == 54);
  CHECK(dar.at("candidate_successes") == 42);
  CHECK(dar.at("difference_points").get<double>() == Approx(-20.0));
  CHECK(dar.at("p_value").get<double>() == Approx(mcnemar_exact_p(12, 0)));
  // Holm over two policies: the smallest p doubled
  CHECK(dar.at("p_holm").get<double>() == Approx(2 * mcnemar_exact_p(12, 0)));
  CHECK(dar.at("verdict") == "regressed");
  CHECK(dar.at("difference_ci")[1].get<double>() < 0);
  CHECK(policy_entry(r, "mdar").at("verdict") == "no significant change");
  // the cell that lost it, Holm over the four cells
  bool found = false;
  for (const Json& cell : r.at("cells"))
    if (cell.at("policy") == "dar" && cell.at("occluders") == 2) {
      found = true;
      CHECK(cell.at("b") == 12);
      CHECK(cell.at("p_holm").get<double>() == Approx(4 * mcnemar_exact_p(12, 0)));
      CHECK(cell.at("verdict") == "regressed");
    }
  CHECK(found);
  // the same drop the other way round is an improvement, not a failure
  const Json better = compare_bench_results(worse, "old.json", base, "new.json");
  CHECK(better.at("regressed") == false);
  CHECK(policy_entry(better, "dar").at("verdict") == "improved");
  // the reports say so in one line and in Markdown
  CHECK(compare_summary_line(r).find("REGRESSED: dar") != std::string::npos);
  CHECK(compare_markdown(r).find("**regressed**") != std::string::npos);
  CHECK(compare_summary_line(same).find("no regression in 2 policies") != std::string::npos);
}

TEST_CASE("compare: the margin fails a small drop that is not significant", "[compare]") {
  const BenchConfig c = small_config();
  const Json base = result_with(c, base_fails);
  // DAR loses 2 of 60: p = 0.5, not significant; its drop may be up to ~9 points
  const Json slightly = result_with(c, [](const std::string& p, int occ, int scene) {
    return base_fails(p, occ, scene) || (p == "dar" && occ == 2 && scene < 2);
  });
  const Json plain = compare_bench_results(base, "base.json", slightly, "cand.json");
  CHECK(plain.at("regressed") == false);
  CHECK(policy_entry(plain, "dar").at("verdict") == "no significant change");
  CompareOptions strict;
  strict.margin = 2;
  const Json gated = compare_bench_results(base, "base.json", slightly, "cand.json", strict);
  CHECK(gated.at("regressed") == true);
  CHECK(policy_entry(gated, "dar").at("within_margin") == false);
  CHECK(policy_entry(gated, "dar").at("drop_upper_points").get<double>() > 2);
  // no discordance in 60 pairs: the drop's bound is z sqrt(2) / 62 = 4.5 points, over 2
  CHECK(policy_entry(gated, "mdar").at("within_margin") == false);
  CHECK(policy_entry(gated, "mdar").at("drop_upper_points").get<double>() ==
        Approx(100 * kZ95 * std::sqrt(2.0) / 62));
  // a margin wide enough passes both
  CompareOptions loose;
  loose.margin = 30;
  CHECK(compare_bench_results(base, "base.json", slightly, "cand.json", loose).at("regressed") ==
        false);
  // and the power says what 60 pairs could not see
  const Json& power = policy_entry(plain, "dar").at("power");
  CHECK(power.at("min_detectable_drop_points").get<double>() > 5);
  CHECK(power.at("scenes_per_cell").get<long>() > 30);
}

TEST_CASE("compare: unpaired policies are reported, the change under test is listed", "[compare]") {
  const BenchConfig c = small_config();
  const Json base = result_with(c, base_fails);
  BenchConfig d = c;
  d.policies = {"dar", "scan"};
  d.policy.candidates.futile_memory = true;
  finalize_bench_config(d);
  const Json cand = result_with(d, base_fails);
  const Json r = compare_bench_results(base, "base.json", cand, "cand.json");
  CHECK(r.at("policies").size() == 1);
  CHECK(r.at("unpaired").at("policies_only_in_baseline") == Json::array({"mdar"}));
  CHECK(r.at("unpaired").at("policies_only_in_candidate") == Json::array({"scan"}));
  bool futile = false;
  for (const Json& ch : r.at("changes"))
    if (ch.at("key") == "candidates.futile_memory") {
      futile = true;
      CHECK(ch.at("baseline") == false);
      CHECK(ch.at("candidate") == true);
    }
  CHECK(futile);
  CHECK(compare_markdown(r).find("candidate only") != std::string::npos);
  CHECK(compare_summary_line(r).find("2 policies in one file only") != std::string::npos);
}

TEST_CASE("compare: another task is refused, naming each key and both values", "[compare]") {
  const BenchConfig c = small_config();
  const Json base = result_with(c, base_fails);
  BenchConfig d = c;
  d.seed = 7;
  d.reveal = 0.8;
  d.generator.min_gap = 0.01;
  finalize_bench_config(d);
  const std::string e = error_of(base, result_with(d, base_fails));
  CHECK(e.find("not the same scenes and task") != std::string::npos);
  CHECK(e.find("seed 0 vs 7") != std::string::npos);
  CHECK(e.find("reveal 0.9 vs 0.8") != std::string::npos);
  CHECK(e.find("generator.min_gap 0.0 vs 0.01") != std::string::npos);
  BenchConfig more = c;
  more.scenes = 31;
  CHECK(error_of(base, result_with(more, base_fails)).find("scenes 30 vs 31") != std::string::npos);
  BenchConfig budget = c;
  budget.max_actions = 5;
  CHECK(error_of(base, result_with(budget, base_fails)).find("max_actions 10 vs 5") !=
        std::string::npos);
  BenchConfig counts = c;
  counts.occluders = {6, 2};  // the same set in another order pairs
  CHECK(error_of(base, result_with(counts, base_fails)).empty());
  counts.occluders = {2, 4};
  CHECK(error_of(base, result_with(counts, base_fails)).find("occluders [2,6] vs [2,4]") !=
        std::string::npos);
}

TEST_CASE("compare: bad inputs are one error each", "[compare][bad_input]") {
  const BenchConfig c = small_config();
  const Json good = result_with(c, base_fails);
  auto refused = [&](Json bad, const std::string& expected) {
    const std::string e = error_of(good, bad);
    INFO(e);
    CHECK(e.find("cand.json") != std::string::npos);
    CHECK(e.find(expected) != std::string::npos);
  };
  refused(Json::array(), "not a bench result");
  Json no_format = good;
  no_format.erase("format");
  refused(no_format, "no \"format\"");
  Json other = good;
  other["format"] = "laxray.bench/2";
  refused(other, "another schema version");
  Json checkpoint = good;
  checkpoint["complete"] = false;
  refused(checkpoint, "unfinished checkpoint");
  Json empty = good;
  empty["rollouts"] = Json::array();
  refused(empty, "has no rollouts");
  Json missing = good;
  missing["rollouts"].erase(missing["rollouts"].begin() + 5);
  refused(missing, "1 of 120 rollouts are missing");
  Json twice = good;
  twice["rollouts"][5] = twice["rollouts"][4];
  refused(twice, "appears twice");
  Json seed = good;
  seed["rollouts"][3]["scene_seed"] = 12345;
  refused(seed, "another scene seed");
  Json field = good;
  field["rollouts"][2]["success"] = "yes";
  refused(field, "rollouts[2].success");
  Json no_config = good;
  no_config.erase("config");
  refused(no_config, "config");
  BenchConfig shard = c;
  shard.shard_index = 1;
  shard.shard_count = 2;
  finalize_bench_config(shard);
  std::vector<RolloutRecord> none;
  Json shard_json = bench_result_json(shard, none, Json::object(), true);
  refused(shard_json, "shard 1/2 of a sharded run");
  // options out of range
  CompareOptions bad_alpha;
  bad_alpha.alpha = 1.5;
  CHECK(error_of(good, good, bad_alpha).find("--alpha") != std::string::npos);
}

TEST_CASE("compare, merge: a configuration far larger than its rollouts is refused at once",
          "[compare][bad_input]") {
  const BenchConfig c = small_config();
  Json huge = result_with(c, base_fails);
  // a corrupt scene count would have every loader allocate 2 x 2 x 2^31 tasks
  huge["config"]["scenes"] = 2147483647;
  const std::string e = error_of(result_with(c, base_fails), huge);
  CHECK(e.find("cand.json: its configuration asks for 8589934588 rollouts") != std::string::npos);
  CHECK_THROWS_WITH(merge_bench_results({huge}, {"huge.json"}),
                    Catch::Contains("far more than the 120 it holds"));
}

// found by fuzz_result: fields of the wrong JSON type reached nlohmann's throwing accessors
TEST_CASE("result loader: a field of the wrong type is one error naming it",
          "[compare][bad_input]") {
  const BenchConfig c = small_config();
  const Json good = result_with(c, base_fails);
  auto loader_error = [](const Json& bad) {
    try {
      (void)bench_config_from_result(bad, "r.json");
      (void)merge_bench_results({bad}, {"r.json"});
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  // `good` with the value at a JSON pointer replaced
  auto with = [&](const char* pointer, const Json& value) {
    Json bad = good;
    bad[Json::json_pointer(pointer)] = value;
    return bad;
  };
  const Json format = with("/format", Json::object());
  CHECK(loader_error(format).find("r.json: not a bench result") != std::string::npos);
  CHECK(error_of(good, format).find("is not laxray.bench/1") != std::string::npos);
  CHECK(loader_error(with("/complete", "yes")) == "r.json.complete must be true or false");
  CHECK(loader_error(with("/timing", 3)) == "r.json.timing must be a JSON object");
  const Json version = with("/config/version", Json::array());
  CHECK(loader_error(version) == "r.json.config.version must be a string");
  CHECK(error_of(good, version).find("cand.json.config.version must be a string") !=
        std::string::npos);
  CHECK(loader_error(with("/timing/wall_seconds", "long")) ==
        "r.json.timing.wall_seconds must be a number");
  // a rollout record reads back to the JSON it came from, or is refused
  CHECK(loader_error(with("/rollouts/1/stepscene", 0)) ==
        "r.json.rollouts[1]: unknown key \"stepscene\"");
  CHECK(loader_error(with("/rollouts/0/perception_iou", -0.5)) ==
        "r.json.rollouts[0].perception_iou must be in [0, 1]");
  CHECK(loader_error(with("/rollouts/0/final_visible_fraction", 1.5)) ==
        "r.json.rollouts[0].final_visible_fraction must be in [0, 1]");
  CHECK(loader_error(with("/rollouts/3/steps", -1)) == "r.json.rollouts[3].steps must be >= 0");
  CHECK(loader_error(good).empty());
}
