// The option tables (base/options.hpp): one message form, the JSON round trip, the documented
// keys are the accepted ones (docs/options.md against the tables), --set, and the shared types.
#include <algorithm>
#include <catch2/catch.hpp>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "laxray/base/error.hpp"
#include "laxray/bench/bench.hpp"
#include "laxray/bench/bench_options.hpp"
#include "laxray/engine/env.hpp"
#include "laxray/engine/generator.hpp"
#include "laxray/engine/noise.hpp"
#include "laxray/io/config_json.hpp"
#include "laxray/io/options_json.hpp"
#include "laxray/policies/option_sections.hpp"
#include "laxray/policies/policy.hpp"

using namespace laxray;

namespace {

// docs/options.md's tables: section -> keys with their documented defaults
std::map<std::string, std::map<std::string, std::string>> documented_options() {
  std::ifstream in(std::string(LAXRAY_SOURCE_DIR) + "/docs/options.md");
  REQUIRE(in.good());
  std::map<std::string, std::map<std::string, std::string>> out;
  std::string section, line;
  while (std::getline(in, line)) {
    if (line.rfind("## The protocol", 0) == 0) section = "";
    if (line.rfind("## `", 0) == 0) section = line.substr(4, line.find('`', 4) - 4);
    if (line.rfind("| `", 0) != 0) continue;
    const size_t k1 = line.find('`', 3);
    const std::string key = line.substr(3, k1 - 3);
    const size_t d0 = line.find("| ", k1) + 2, d1 = line.find(" |", d0);
    out[section][key] = line.substr(d0, d1 - d0);
  }
  return out;
}

std::set<std::string> key_set(const std::vector<std::string>& keys) {
  return {keys.begin(), keys.end()};
}

}  // namespace

TEST_CASE("options: the documented keys are exactly the accepted ones", "[options]") {
  const auto docs = documented_options();
  std::set<std::string> sections;
  for (const BenchSection& s : bench_sections()) {
    INFO("section \"" << s.name << "\"");
    sections.insert(s.name);
    REQUIRE(docs.count(s.name));
    std::set<std::string> documented;
    for (const auto& [key, def] : docs.at(s.name)) documented.insert(key);
    CHECK(documented == key_set(s.table->keys()));
    // each documented default, set through --set, is the default: the page tells the truth
    for (const auto& [key, def] : docs.at(s.name)) {
      INFO(key << " = " << def);
      BenchConfig c;
      apply_bench_setting(c, (s.name.empty() ? "" : s.name + ".") + key + "=" + def, "--set");
      CHECK(bench_config_to_json(c) == bench_config_to_json(BenchConfig{}));
    }
  }
  sections.insert({"generator", "noise"});
  for (const auto& [name, keys] : docs) CHECK(sections.count(name));
  std::set<std::string> gen, noise;
  for (const auto& [key, def] : docs.at("generator")) gen.insert(key);
  for (const auto& [key, def] : docs.at("noise")) noise.insert(key);
  CHECK(gen == key_set(generator_option_table().keys()));
  CHECK(noise == key_set(noise_option_table().keys()));
}

TEST_CASE("options: one message form for a bad value, whatever the parser", "[options]") {
  BenchConfig c;
  const Json bad = Json::parse(R"({"belief": {"samples": 0}})");
  CHECK_THROWS_WITH(apply_bench_config_json(c, bad, "s.json"),
                    "s.json.belief.samples must be an integer in [1, 256] (got 0)");
  CHECK_THROWS_WITH(
      apply_bench_setting(c, "belief.samples=0", "--set"),
      "--set belief.samples=0: belief.samples must be an integer in [1, 256] (got 0)");
  c.policy.belief.samples = 0;  // a C++ caller: finalize names it the same way
  CHECK_THROWS_WITH(finalize_bench_config(c),
                    "bench.belief.samples must be an integer in [1, 256] (got 0)");
  CHECK_THROWS_WITH(apply_bench_config_json(c, Json::parse(R"({"der": {"entropy": "x"}})"), "f"),
                    "f.der.entropy must be one of \"paper\", \"normalised\" (got \"x\")");
  CHECK_THROWS_WITH(apply_bench_config_json(c, Json::parse(R"({"unveil": {"sweep": 1}})"), "f"),
                    "f.unveil.sweep must be true or false (got 1)");
  CHECK_THROWS_WITH(apply_bench_config_json(c, Json::parse(R"({"oracle": {"nx": 201}})"), "f"),
                    "f.oracle.nx must be an integer in [1, 200] (got 201)");
  CHECK_THROWS_WITH(apply_bench_config_json(c, Json::parse(R"({"belief": {"sample": 2}})"), "f"),
                    Catch::StartsWith("f.belief: unknown belief key \"sample\" (known: samples,"));
  CHECK_THROWS_WITH(apply_bench_setting(c, "beleif.samples=2", "--set"),
                    Catch::Contains("unknown section \"beleif\""));
  CHECK_THROWS_WITH(apply_bench_setting(c, "samples", "--set"),
                    Catch::Contains("expected section.key=value"));
  // the generator's min <= max rules, from the shared object prior
  CHECK_THROWS_WITH(generator_config_from_json(Json::parse(R"({"cuboid_side_min": 0.2})"), "g"),
                    "g.cuboid_side_min must be <= g.cuboid_side_max (got 0.2 > 0.1)");
}

TEST_CASE("options: --set values are JSON, else strings", "[options]") {
  BenchConfig c;
  apply_bench_setting(c, "belief.samples=16", "--set");
  apply_bench_setting(c, "der.entropy=normalised", "--set");
  apply_bench_setting(c, "unveil.sweep=false", "--set");
  apply_bench_setting(c, "reveal=0.8", "--set");
  apply_bench_setting(c, "candidates.baseline_cover_rule=false", "--set");
  CHECK(c.policy.belief.samples == 16);
  CHECK(c.policy.der.entropy == DerOptions::Entropy::kNormalised);
  CHECK_FALSE(c.policy.unveil.sweep);
  CHECK(c.reveal == 0.8);
  CHECK_FALSE(c.policy.candidates.baseline_cover_rule);
  // and they reach the policies as the scenario file's keys do
  CHECK(bench_policy_options(c).belief.samples == 16);
}

TEST_CASE("options: --set reaches the generator and the noise model", "[options]") {
  BenchConfig c;
  // a scenario file's generator first: --set changes one key and keeps the others
  apply_bench_config_json(c, Json::parse(R"({"generator": {"min_gap": 0.002}})"), "s.json");
  apply_bench_setting(c, "generator.max_attempts=5", "--set");
  CHECK(c.generator.max_attempts == 5);
  CHECK(c.generator.min_gap == 0.002);
  apply_bench_setting(c, "generator.cuboid_side_max=0.09", "--set");
  CHECK(c.generator.objects.cuboid_side_max == 0.09);
  apply_bench_setting(c, "noise.depth_sigma_base=0.001", "--set");
  apply_bench_setting(c, "noise.seed=7", "--set");
  CHECK(c.noise.depth_sigma_base == 0.001);
  CHECK(c.noise.seed == 7);
  finalize_bench_config(c);
  const Json j = bench_config_to_json(c);
  CHECK(j["generator"]["max_attempts"] == 5);
  CHECK_FALSE(j["generator"].contains("occluders"));  // set per scene
  CHECK(j["noise"]["depth_sigma_base"] == 0.001);
  CHECK(j["noise"]["format"] == kNoiseFormat);
  // bad values name the setting and the field, one form
  CHECK_THROWS_WITH(apply_bench_setting(c, "generator.max_attempts=0", "--set"),
                    "--set generator.max_attempts=0: generator.max_attempts must be an integer in "
                    "[1, 2147483647] (got 0)");
  CHECK_THROWS_WITH(apply_bench_setting(c, "noise.dropout_probability=2", "--set"),
                    Catch::StartsWith("--set noise.dropout_probability=2: "
                                      "noise.dropout_probability must be"));
  CHECK_THROWS_WITH(apply_bench_setting(c, "generator.nope=1", "--set"),
                    Catch::Contains("unknown generator key \"nope\""));
  // the noise model's sensor-free default is not written
  BenchConfig plain;
  finalize_bench_config(plain);
  CHECK_FALSE(bench_config_to_json(plain).contains("noise"));
}

TEST_CASE("options: the protocol's flags go through its rows", "[options]") {
  BenchConfig c;
  apply_bench_flag(c, "reveal", "0.8", "--reveal");
  apply_bench_flag(c, "max_actions", "7", "--max-actions");
  apply_bench_flag(c, "fcn_model", "7", "--fcn-model");  // a path, as it is
  CHECK(c.reveal == 0.8);
  CHECK(c.max_actions == 7);
  CHECK(c.fcn_model == "7");
  CHECK_THROWS_WITH(apply_bench_flag(c, "scenes", "1.5", "--scenes"),
                    Catch::StartsWith("--scenes must be an integer"));
  // the range is checked with the flag, naming it; a C++ caller's value is finalize's
  CHECK_THROWS_WITH(apply_bench_flag(c, "reveal", "2", "--reveal"),
                    "--reveal must be a number in (0, 1] (got 2)");
  CHECK(c.reveal == 0.8);
  c.reveal = 2;
  CHECK_THROWS_WITH(finalize_bench_config(c), "bench.reveal must be a number in (0, 1] (got 2)");
  // the commands that take them outside a scenario file (optimal, plan) check the same rows
  OptionValue reveal;
  reveal.real = 2;
  CHECK_THROWS_WITH(protocol_spec("reveal", "--reveal").check(reveal, "--reveal"),
                    "--reveal must be a number in (0, 1] (got 2)");
  // one default for each: the bench's, the env's and the rollout's
  CHECK(BenchConfig{}.reveal == kDefaultReveal);
  CHECK(BenchConfig{}.max_actions == kDefaultMaxActions);
  CHECK(EnvConfig{}.max_actions == kDefaultMaxActions);
}

TEST_CASE("options: a result's config round-trips through the tables", "[options]") {
  BenchConfig c;
  c.policies = {"dar", "belief", "optimal"};
  apply_bench_setting(c, "belief.hidden_max=3", "--set");
  apply_bench_setting(c, "optimal.beam_width=50", "--set");
  apply_bench_setting(c, "oracle.depth_tolerance=0.004", "--set");
  apply_bench_setting(c, "der.cover_rule=none", "--set");
  finalize_bench_config(c);
  const Json j = bench_config_to_json(c);
  BenchConfig back;
  apply_bench_config_json(back, j, "config");
  finalize_bench_config(back);
  CHECK(bench_config_to_json(back) == j);
  CHECK(back.policy.belief.hidden_max == 3);
  CHECK(back.optimal.beam_width == 50);
  // belief's and the optimum's sections only when they run (other results keep their form)
  BenchConfig plain;
  finalize_bench_config(plain);
  CHECK_FALSE(bench_config_to_json(plain).contains("belief"));
  CHECK_FALSE(bench_config_to_json(plain).contains("optimal"));
}

TEST_CASE("options: a policy's keywords go through its own sections, then candidates",
          "[options]") {
  PolicyOptions o;
  OptionValue v;
  v.integer = 32;
  set_policy_option("belief", o, "samples", v, "Policy belief");
  CHECK(o.belief.samples == 32);
  v = {};
  v.flag = true;
  set_policy_option("belief", o, "blade_margin", v, "Policy belief");
  CHECK(o.candidates.blade_margin);
  v = {};
  v.text = "greedy";
  set_policy_option("der3", o, "lookahead", v, "Policy der3");
  CHECK(o.der.lookahead == DerOptions::Lookahead::kGreedy);
  CHECK_THROWS_WITH(set_policy_option("dar", o, "samples", v, "Policy dar"),
                    Catch::StartsWith("Policy dar: unknown option \"samples\" of policy dar"));
  v = {};
  v.integer = 9;
  CHECK_THROWS_WITH(set_policy_option("unveil", o, "horizon", v, "Policy unveil"),
                    "Policy unveil.horizon must be an integer in [1, 4] (got 9)");
}

TEST_CASE("options: belief's prior is the generator's, one type", "[options]") {
  BenchConfig c;
  c.generator.objects.cylinder_sides = 7;
  c.generator.objects.cuboid_height = 0.12;
  const BeliefOptions b = belief_options(c);
  CHECK(b.prior.cylinder_sides == 7);
  CHECK(b.prior.cuboid_height == 0.12);
  // a scenario's belief section cannot set it behind the generator's back
  CHECK_THROWS_WITH(
      apply_bench_config_json(c, Json::parse(R"({"belief": {"cylinder_sides": 5}})"), "f"),
      Catch::Contains("unknown belief key \"cylinder_sides\""));
}

TEST_CASE("policies: one registry for every list of names", "[options][policies]") {
  std::set<std::string> built_in;
  for (const PolicyInfo& p : built_in_policies()) built_in.insert(p.name);
  CHECK(built_in == std::set<std::string>{"scan", "gupta", "mdar", "dar", "der", "unveil", "belief",
                                          "random", "darss", "mctsss", "optimal"});
  const std::vector<std::string> names = policy_names();
  for (const char* n :
       {"scan", "gupta", "mdar", "dar", "der1", "der2", "der3", "unveil", "belief", "optimal"})
    CHECK(std::find(names.begin(), names.end(), n) != names.end());
  OraclePerception probe;
  for (const PolicyInfo& p : built_in_policies()) {
    INFO(p.name);
    if (p.privileged) {
      CHECK_THROWS_WITH(make_policy(p.name, probe), Catch::Contains("the bench runs it"));
      continue;
    }
    const std::string name = p.name == "der" ? "der2" : p.name;
    CHECK(make_policy(name, probe)->name() == name);
    // each section a policy reads has a table
    for (const std::string& s : p.sections) CHECK_NOTHROW(policy_option_table(s));
  }
  CHECK_THROWS_WITH(make_policy("nope", probe), Catch::Contains(policy_names_text()));
  // the error and help text name every built-in
  for (const std::string& n : built_in) CHECK_THAT(policy_names_text(), Catch::Contains(n));
}

TEST_CASE("policies: a built-in row's own section is named after it and read by it alone",
          "[options][policies]") {
  // the shared sections first, then each row's own in the rows' order
  const std::vector<OptionSection>& sections = option_sections();
  REQUIRE(sections.size() >= 2);
  CHECK(sections[0].name == "candidates");
  CHECK(sections[1].name == "history");
  CHECK(sections[0].policies.empty());
  CHECK(sections[1].policies.empty());
  std::vector<std::string> own;
  for (size_t i = 2; i < sections.size(); ++i) {
    INFO(sections[i].name);
    CHECK(sections[i].policies == std::vector<std::string>{sections[i].name});
    CHECK((sections[i].table != nullptr) != (sections[i].optimal != nullptr));
    own.push_back(sections[i].name);
  }
  CHECK(own == std::vector<std::string>{"gupta", "der", "unveil", "belief", "random", "darss",
                                        "mctsss", "optimal"});
  for (const PolicyInfo& p : built_in_policies()) {
    INFO(p.name);
    std::vector<std::string> expected;
    if (!p.privileged) expected = {"candidates", "history"};
    if (std::find(own.begin(), own.end(), p.name) != own.end()) expected.push_back(p.name);
    CHECK(p.sections == expected);
  }
  // a row's section reaches its policy's options through its PolicyOptions member
  PolicyOptions o;
  OptionValue v;
  v.seed = 3;
  set_policy_option("random", o, "seed", v, "Policy random");
  CHECK(o.random.seed == 3);
  // and is written in a result's config by its rule: random's only when random runs
  BenchConfig plain, with_random;
  with_random.policies = {"dar", "random"};
  finalize_bench_config(plain);
  finalize_bench_config(with_random);
  CHECK_FALSE(bench_config_to_json(plain).contains("random"));
  CHECK(bench_config_to_json(with_random).contains("random"));
  CHECK(bench_config_to_json(plain).contains("der"));  // always written
}

TEST_CASE("options: the occluder counts and the DER horizons are list rows, one message form",
          "[options]") {
  BenchConfig c;
  // a scenario file, --set (JSON) and the command line's comma list reach the same rows
  apply_bench_config_json(c, Json::parse(R"({"occluders": [3, 5], "horizons": [2]})"), "s.json");
  CHECK(c.occluders == std::vector<int>{3, 5});
  CHECK(c.horizons == std::vector<int>{2});
  apply_bench_setting(c, "occluders=[4]", "--set");
  CHECK(c.occluders == std::vector<int>{4});
  apply_bench_flag(c, "occluders", "2, 6", "--occluders");
  CHECK(c.occluders == std::vector<int>{2, 6});
  apply_bench_flag(c, "horizons", "1,3", "--horizons");
  CHECK(c.horizons == std::vector<int>{1, 3});
  // the range is checked where the value enters, in the table's one form
  CHECK_THROWS_WITH(apply_bench_config_json(c, Json::parse(R"({"occluders": [2, 300]})"), "s.json"),
                    "s.json.occluders must be a list of integers in [0, 200] (got [2, 300])");
  CHECK_THROWS_WITH(apply_bench_config_json(c, Json::parse(R"({"occluders": "2,4"})"), "s.json"),
                    "s.json.occluders must be a list of integers in [0, 200] (got \"2,4\")");
  CHECK_THROWS_WITH(apply_bench_config_json(c, Json::parse(R"({"occluders": [2, 4.5]})"), "s.json"),
                    "s.json.occluders must be a list of integers in [0, 200] (got [2,4.5])");
  CHECK_THROWS_WITH(apply_bench_config_json(c, Json::parse(R"({"horizons": [0]})"), "s.json"),
                    "s.json.horizons must be a list of integers in [1, 10] (got [0])");
  CHECK_THROWS_WITH(
      apply_bench_setting(c, "horizons=[11]", "--set"),
      "--set horizons=[11]: horizons must be a list of integers in [1, 10] (got [11])");
  CHECK_THROWS_WITH(apply_bench_flag(c, "occluders", "2,x", "--occluders"),
                    Catch::StartsWith("--occluders must be a list of integers in [0, 200]"));
  CHECK_THROWS_WITH(apply_bench_flag(c, "occluders", "2,300", "--occluders"),
                    "--occluders must be a list of integers in [0, 200] (got [2, 300])");
  CHECK_THROWS_WITH(apply_bench_flag(c, "scenes", "0", "--scenes"),
                    Catch::StartsWith("--scenes must be"));
  // a C++ caller's values: finalize names them the same way, before the horizons are folded in
  BenchConfig cpp;
  cpp.occluders = {2, 201};
  CHECK_THROWS_WITH(finalize_bench_config(cpp),
                    "bench.occluders must be a list of integers in [0, 200] (got [2, 201])");
  cpp.occluders = {2};
  cpp.horizons = {11};
  CHECK_THROWS_WITH(finalize_bench_config(cpp),
                    "bench.horizons must be a list of integers in [1, 10] (got [11])");
  // the occluder range is the generator's row's: one range for a scene's count
  CHECK(generator_option_table().row("occluders", "g", "generator").spec.range.hi ==
        bench_section("", "bench").table->row("occluders", "b", "bench").spec.range.hi);
  // the horizons are folded into the policies, never written; the counts are
  cpp.horizons = {2};
  finalize_bench_config(cpp);
  const Json j = bench_config_to_json(cpp);
  CHECK_FALSE(j.contains("horizons"));
  CHECK(j["occluders"] == Json({2}));
  CHECK(std::find(cpp.policies.begin(), cpp.policies.end(), "der2") != cpp.policies.end());
}
