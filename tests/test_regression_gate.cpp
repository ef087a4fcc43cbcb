// The success-rate gate on the project's own CI protocol: DAR's 320 rollouts of
// scenarios/ci_regression.json against the committed baseline. A planted regression (DAR under a
// strong perception error) is caught; an identical rerun and a neutral change (another thread
// count) pass; and `laxray compare` exits 0 / 1 / 2 accordingly, writing a new baseline only when
// it may.
#include <catch2/catch.hpp>
#include <filesystem>
#include <string>

#include "ci_protocol.hpp"
#include "file_helpers.hpp"
#include "laxray/bench/bench.hpp"
#include "laxray/bench/bench_compare.hpp"
#include "laxray/bench/bench_result.hpp"

using namespace laxray;
namespace fs = std::filesystem;

namespace {

// DAR alone on the whole CI protocol (the gate pairs only the same scenes), on `threads`
Json dar_run(int threads, bool planted) {
  BenchConfig config = test::ci_protocol(false);
  config.policies = {"dar"};
  if (planted) {
    // bands of P_t's columns lose their mass with probability 0.7: about 9 points fewer
    config.perception_error.kind = PerceptionErrorOptions::Kind::kMissed;
    config.perception_error.strength = 0.7;
  }
  finalize_bench_config(config);
  BenchRunOptions run;
  run.threads = threads;
  return bench_result_json(run_bench(config, run));
}

// a smaller protocol for the command's tests: DAR at {2, 6} x 40 scenes, planted = every P_t's
// mass moved where nothing can hide (about 20 points fewer)
Json small_run(bool planted) {
  BenchConfig config;
  config.policies = {"dar"};
  config.occluders = {2, 6};
  config.scenes = 40;
  if (planted) {
    config.perception_error.kind = PerceptionErrorOptions::Kind::kSpurious;
    config.perception_error.strength = 1.0;
  }
  finalize_bench_config(config);
  return bench_result_json(run_bench(config));
}

const Json& dar_entry(const Json& report) {
  REQUIRE(report.at("policies").size() == 1);
  const Json& p = report.at("policies")[0];
  REQUIRE(p.at("policy") == "dar");
  return p;
}

}  // namespace

TEST_CASE("gate: a planted regression is caught, identical and neutral reruns pass",
          "[regression][gate]") {
  const Json baseline = test::ci_baseline();
  const Json same = dar_run(2, false), planted = dar_run(2, true), one_thread = dar_run(1, false);

  // the planted regression: DAR's pooled test, after Holm
  const Json bad = compare_bench_results(baseline, "baseline", planted, "planted");
  INFO(compare_markdown(bad));
  CHECK(bad.at("regressed") == true);
  CHECK(bad.at("regressed_policies") == Json::array({"dar"}));
  const Json& dar = dar_entry(bad);
  CHECK(dar.at("verdict") == "regressed");
  CHECK(dar.at("b").get<long>() > 3 * dar.at("c").get<long>());
  CHECK(dar.at("difference_points").get<double>() < -5);
  // the other nine policies are reported as not compared, the error model as the change
  CHECK(bad.at("unpaired").at("policies_only_in_baseline").size() == 9);
  bool listed = false;
  for (const Json& c : bad.at("changes")) listed |= c.at("key") == "perception_error.kind";
  CHECK(listed);
  // and the protocol can see such a drop: 80 % power for 10 points at its observed discordance
  CHECK(dar.at("power").at("min_detectable_drop_points").get<double>() <= 10);

  // the same run again: every pair concordant
  const Json ok = compare_bench_results(baseline, "baseline", same, "rerun");
  CHECK(ok.at("regressed") == false);
  CHECK(dar_entry(ok).at("b") == 0);
  CHECK(dar_entry(ok).at("c") == 0);
  // another thread count: the same rollouts, the thread count listed as the change
  const Json neutral = compare_bench_results(same, "two threads", one_thread, "one thread");
  CHECK(neutral.at("regressed") == false);
  CHECK(dar_entry(neutral).at("b") == 0);
  CHECK(dar_entry(neutral).at("c") == 0);
  bool threads = false;
  for (const Json& c : neutral.at("changes")) threads |= c.at("key") == "machine.threads";
  CHECK(threads);
}

TEST_CASE("gate: laxray compare's exit status, outputs and accepted regressions",
          "[regression][gate][cli]") {
  test::Scratch s("laxray_test_gate");
  const Json baseline = small_run(false);
  test::write_text(s("base.json"), baseline.dump(2) + "\n");
  test::write_text(s("again.json"), small_run(false).dump(2) + "\n");
  test::write_text(s("planted.json"), small_run(true).dump(2) + "\n");

  // 0: no regression; the Markdown on stdout, one summary line on stderr
  const std::string pair = "'" + s("base.json") + "' '" + s("again.json") + "'";
  test::CliRun r =
      test::run_laxray(s.dir.string(), "compare " + pair + " --json '" + s("ok.json") + "'");
  CHECK(r.code == 0);
  CHECK(r.out.find("## laxray compare: no regression") != std::string::npos);
  CHECK(r.err.find("compare: no regression in 1 policies") != std::string::npos);
  CHECK(read_json_file(s("ok.json")).at("format") == kCompareFormat);

  // 1: regressed; no baseline written without a reason, one with it (the reason recorded)
  const std::string planted = "'" + s("base.json") + "' '" + s("planted.json") + "'";
  r = test::run_laxray(s.dir.string(),
                       "compare " + planted + " -q --write-baseline '" + s("new.json") + "'");
  CHECK(r.code == 1);
  CHECK(r.err.find("compare: REGRESSED: dar") != std::string::npos);
  CHECK(r.err.find("no baseline written") != std::string::npos);
  CHECK(!fs::exists(s("new.json")));
  r = test::run_laxray(s.dir.string(), "compare " + planted +
                                           " -q --accept-regression 'planted on purpose' "
                                           "--write-baseline '" +
                                           s("new.json") + "'");
  CHECK(r.code == 0);
  const Json accepted = read_json_file(s("new.json"));
  CHECK(accepted.at("accepted_regression").at("reason") == "planted on purpose");
  CHECK(accepted.at("accepted_regression").at("regressed") == Json::array({"dar"}));
  CHECK(accepted.at("rollouts") == read_json_file(s("planted.json")).at("rollouts"));
  // a baseline that passes the gate is written as the candidate, byte for byte
  r = test::run_laxray(s.dir.string(),
                       "compare " + pair + " -q --write-baseline '" + s("passed.json") + "'");
  CHECK(r.code == 0);
  CHECK(test::slurp(s("passed.json")) == test::slurp(s("again.json")));

  // 2: bad input and usage, one error line, no report file
  const std::string text = test::slurp(s("base.json"));
  test::write_text(s("cut.json"), text.substr(0, text.size() / 2));
  Json other = baseline;
  other["config"]["reveal"] = 0.8;
  test::write_text(s("other.json"), other.dump());
  for (const auto& [args, expected] : std::vector<std::pair<std::string, std::string>>{
           {"'" + s("base.json") + "' '" + s("cut.json") + "'", "cut.json: malformed JSON"},
           {"'" + s("base.json") + "' '" + s("other.json") + "'", "reveal 0.9 vs 0.8"},
           {"'" + s("base.json") + "' '" + s("base.json") + "'", "are the same file"},
           {"'" + s("base.json") + "' '" + s("missing.json") + "'", "missing.json"},
           {pair + " --margin -1", "--margin"},
           {pair + " --alpha 0", "--alpha"},
           {"'" + s("base.json") + "'", "candidate is required"}}) {
    r = test::run_laxray(s.dir.string(), "compare " + args + " --json '" + s("bad.json") + "'");
    INFO(args << "\n" << r.err);
    CHECK(r.code == 2);
    CHECK(r.err.find(expected) != std::string::npos);
    CHECK(!fs::exists(s("bad.json")));
  }
}
