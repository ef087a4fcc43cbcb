// laxray bench and merge: determinism over thread counts and shard splits (byte-identical apart
// from timing), seeds, resume, scenario files, clear failures without output, and the CI
// regression against tests/baselines/ci_regression.json.
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "ci_protocol.hpp"
#include "file_helpers.hpp"
#include "laxray/base/error.hpp"
#include "laxray/bench/bench.hpp"
#include "laxray/bench/bench_result.hpp"

using namespace laxray;
namespace fs = std::filesystem;

namespace {

// a small protocol that runs in about a second
const std::string kSmall = " --policies scan,dar,der1 --occluders 2,4 --scenes 3 --quiet";

// a fresh scratch folder per test case
struct Scratch : test::Scratch {
  explicit Scratch(const std::string& tag) : test::Scratch("laxray_test_bench_" + tag) {}
};

// run the CLI; returns its exit status, stderr kept in `err` when given
int run_cli(const std::string& args, const std::string& err = "") {
  const std::string cmd = std::string(LAXRAY_CLI) + " " + args + " > /dev/null 2> " +
                          (err.empty() ? std::string("/dev/null") : err);
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// the file's bytes before "timing" (keys are sorted: timing is the last one)
std::string before_timing(const std::string& path) {
  const std::string text = read_text(path);
  const size_t at = text.find("\n  \"timing\":");
  REQUIRE(at != std::string::npos);
  return text.substr(0, at);
}

BenchTaskKey key_of(const Json& r) {
  return {r.at("policy").get<std::string>(), r.at("occluders").get<int>(),
          r.at("scene").get<int>()};
}

}  // namespace

TEST_CASE("bench: --threads 1 and 2 give the same bytes apart from timing", "[bench][cli]") {
  Scratch s("threads");
  REQUIRE(run_cli("bench" + kSmall + " --threads 1 -o " + s("t1.json")) == 0);
  REQUIRE(run_cli("bench" + kSmall + " --threads 2 -o " + s("t2.json")) == 0);
  CHECK(before_timing(s("t1.json")) == before_timing(s("t2.json")));
  const Json a = read_json_file(s("t1.json")), b = read_json_file(s("t2.json"));
  CHECK(a["timing"]["threads"] == 1);
  CHECK(b["timing"]["threads"] == 2);
  CHECK(a["rollouts"].size() == 18);
  CHECK(a["cells"].size() == 6);
  CHECK(a["complete"] == true);
  CHECK(a["config"]["version"] == LAXRAY_VERSION);
}

TEST_CASE("bench: shards merged equal the unsharded run", "[bench][cli]") {
  Scratch s("shards");
  REQUIRE(run_cli("bench" + kSmall + " -o " + s("all.json")) == 0);
  // two shards as separate processes, at the same time
  const std::string cli = LAXRAY_CLI;
  const std::string both = "(" + cli + " bench" + kSmall + " --shard 0/2 -o " + s("s0.json") +
                           " & " + cli + " bench" + kSmall + " --shard 1/2 -o " + s("s1.json") +
                           "; wait)";
  REQUIRE(std::system(both.c_str()) == 0);
  const Json s0 = read_json_file(s("s0.json")), s1 = read_json_file(s("s1.json"));
  CHECK(s0["rollouts"].size() + s1["rollouts"].size() == 18);
  CHECK(s0["config"]["shard"]["index"] == 0);
  CHECK(s1["config"]["shard"]["count"] == 2);
  REQUIRE(run_cli("merge " + s("s0.json") + " " + s("s1.json") + " -q -o " + s("merged.json")) ==
          0);
  CHECK(before_timing(s("merged.json")) == before_timing(s("all.json")));
  CHECK(read_json_file(s("merged.json"))["timing"]["merged_from"] == 2);

  // three shards, merged in another order
  for (int i = 0; i < 3; ++i)
    REQUIRE(run_cli("bench" + kSmall + " --threads 1 --shard " + std::to_string(i) + "/3 -o " +
                    s("t" + std::to_string(i) + ".json")) == 0);
  REQUIRE(run_cli("merge " + s("t2.json") + " " + s("t0.json") + " " + s("t1.json") + " -o " +
                  s("merged3.json") + " --markdown " + s("merged3.md")) == 0);
  CHECK(before_timing(s("merged3.json")) == before_timing(s("all.json")));
  CHECK(read_text(s("merged3.md")).find("| Occluders |") != std::string::npos);

  // each result says where it ran (timing.machine), and the merge keeps every shard's
  const Json all = read_json_file(s("all.json"));
  const Json& m = all.at("timing").at("machine");
  for (const char* key : {"host_name", "cpu_model", "compiler", "build_type", "laxray", "embree",
                          "opencv", "glibc", "date"})
    CHECK(!m.at(key).get<std::string>().empty());
  CHECK(m.at("num_cpus").get<int>() >= 1);
  CHECK(m.at("threads") == all.at("timing").at("threads"));
  const char* isa = std::getenv("LAXRAY_EMBREE_ISA");
  CHECK(m.at("embree_isa") == (isa && *isa ? isa : "auto"));
  const Json merged = read_json_file(s("merged3.json"));
  REQUIRE(merged.at("timing").at("shards").size() == 3);
  for (const Json& shard : merged["timing"]["shards"])
    CHECK(shard.at("timing").at("machine").at("cpu_model") == m.at("cpu_model"));
  CHECK(read_text(s("merged3.md")).find(", on " + m.at("cpu_model").get<std::string>()) !=
        std::string::npos);
}

// the stacked protocol's policies (pick-and-places, the optimum's pick-and-place search) split
// over shards and threads: the merged result is the unsharded run's, byte for byte
TEST_CASE("bench: stacked shards and threads merged equal the unsharded run", "[bench][cli]") {
  Scratch s("stacked_shards");
  const std::string stacked = " --config " + std::string(LAXRAY_SOURCE_DIR) +
                              "/scenarios/stacked.json --policies darss,mctsss,optimal" +
                              " --occluders 5,8 --scenes 2 --quiet";
  REQUIRE(run_cli("bench" + stacked + " --threads 1 -o " + s("all.json")) == 0);
  for (int i = 0; i < 2; ++i)
    REQUIRE(run_cli("bench" + stacked + " --threads 2 --shard " + std::to_string(i) + "/2 -o " +
                    s("s" + std::to_string(i) + ".json")) == 0);
  REQUIRE(run_cli("merge " + s("s1.json") + " " + s("s0.json") + " -q -o " + s("merged.json")) ==
          0);
  CHECK(before_timing(s("merged.json")) == before_timing(s("all.json")));
  CHECK(read_json_file(s("all.json"))["rollouts"].size() == 12);
}

TEST_CASE("merge: duplicate, missing and mismatched shards are clear errors", "[bench][cli]") {
  Scratch s("merge_errors");
  REQUIRE(run_cli("bench" + kSmall + " --shard 0/2 -o " + s("s0.json")) == 0);
  REQUIRE(run_cli("bench" + kSmall + " --shard 1/2 -o " + s("s1.json")) == 0);
  REQUIRE(run_cli("bench" + kSmall + " --shard 1/2 --seed 7 -o " + s("s1_seed7.json")) == 0);
  const std::string out = s("merged.json"), err = s("err.txt");
  CHECK(run_cli("merge " + s("s0.json") + " " + s("s0.json") + " " + s("s1.json") + " -o " + out,
                err) == 1);
  CHECK(read_text(err).find("duplicate rollout") != std::string::npos);
  CHECK(run_cli("merge " + s("s0.json") + " -o " + out, err) == 1);
  CHECK(read_text(err).find("missing") != std::string::npos);
  CHECK(run_cli("merge " + s("s0.json") + " " + s("s1_seed7.json") + " -o " + out, err) == 1);
  CHECK(read_text(err).find("config.seed differs") != std::string::npos);
  CHECK(run_cli("merge " + s("nope.json") + " -o " + out, err) == 1);
  // a stopped shard's checkpoint is named, not merged
  Json partial = read_json_file(s("s1.json"));
  partial["complete"] = false;
  std::ofstream(s("s1_partial.json")) << partial.dump(2);
  CHECK(run_cli("merge " + s("s0.json") + " " + s("s1_partial.json") + " -o " + out, err) == 1);
  CHECK(read_text(err).find(s("s1_partial.json") + " is an unfinished checkpoint") !=
        std::string::npos);
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("bench: another seed gives other scenes and rollouts", "[bench][cli]") {
  Scratch s("seed");
  REQUIRE(run_cli("bench" + kSmall + " -o " + s("a.json")) == 0);
  REQUIRE(run_cli("bench" + kSmall + " --seed 1 -o " + s("b.json")) == 0);
  const Json a = read_json_file(s("a.json")), b = read_json_file(s("b.json"));
  REQUIRE(a["rollouts"].size() == b["rollouts"].size());
  size_t same_seed = 0, same_hash = 0;
  for (size_t i = 0; i < a["rollouts"].size(); ++i) {
    same_seed += a["rollouts"][i]["scene_seed"] == b["rollouts"][i]["scene_seed"];
    same_hash += a["rollouts"][i]["trace_hash"] == b["rollouts"][i]["trace_hash"];
  }
  CHECK(same_seed == 0);
  CHECK(same_hash < a["rollouts"].size());
  CHECK(b["config"]["seed"] == 1);
}

TEST_CASE("bench: bad options fail with a clear error and no output file", "[bench][cli]") {
  Scratch s("bad");
  const std::string out = s("out.json"), err = s("err.txt");
  for (const char* shard : {"2/2", "1", "a/b", "-1/2", "1/0", "0/2/3", ""}) {
    INFO("--shard " << shard);
    CHECK(run_cli("bench" + kSmall + " --shard '" + shard + "' -o " + out, err) != 0);
    CHECK_FALSE(fs::exists(out));
  }
  CHECK(run_cli("bench" + kSmall + " --shard 2/2 -o " + out, err) == 1);
  CHECK(read_text(err).find("0 <= i < n") != std::string::npos);

  CHECK(run_cli("bench --policies scan,nosuch --scenes 1 -q -o " + out, err) == 1);
  CHECK(read_text(err).find("nosuch") != std::string::npos);
  CHECK(run_cli("bench" + kSmall + " --perception fcn --fcn-model " + s("none.onnx") + " -o " + out,
                err) == 1);
  CHECK(read_text(err).find("none.json: cannot open the model card") != std::string::npos);
  CHECK(run_cli("bench" + kSmall + " --perception nosuch -o " + out, err) == 1);
  CHECK(read_text(err).find("--perception must be one of \"oracle\", \"fcn\" (got \"nosuch\")") !=
        std::string::npos);
  CHECK(run_cli("bench --policies dar --scenes 0 -q -o " + out, err) == 1);
  CHECK(run_cli("bench --policies dar,dar --scenes 1 -q -o " + out, err) == 1);
  CHECK(run_cli("bench --policies dar --occluders 2,2 --scenes 1 -q -o " + out, err) == 1);
  // the list rows' ranges, in the tables' one form (the generator's count range, DER's horizons)
  CHECK(run_cli("bench --policies dar --occluders 2,300 --scenes 1 -q -o " + out, err) == 1);
  // the error names the flag the user typed
  CHECK(read_text(err).find("--occluders must be a list of integers in [0, 200] (got [2, "
                            "300])") != std::string::npos);
  CHECK(run_cli("bench --policies dar --occluders 2,x --scenes 1 -q -o " + out, err) == 1);
  CHECK(read_text(err).find("--occluders must be a list of integers") != std::string::npos);
  CHECK(run_cli("bench --policies dar --horizons 11 --scenes 1 -q -o " + out, err) == 1);
  CHECK(read_text(err).find("--horizons must be a list of integers in [1, 10] (got [11])") !=
        std::string::npos);
  for (const char* seconds : {"-1", "nan", "inf"}) {
    INFO("--checkpoint-seconds " << seconds);
    CHECK(run_cli("bench" + kSmall + " --checkpoint-seconds " + seconds + " -o " + out, err) == 1);
    CHECK(read_text(err).find("--checkpoint-seconds must be") != std::string::npos);
  }
  CHECK_FALSE(fs::exists(out));

  // unwritable -o: its "folder" is a file; fails before running anything
  std::ofstream(s("plain")) << "x";
  CHECK(run_cli("bench" + kSmall + " -o " + s("plain") + "/out.json", err) == 1);
  CHECK(read_text(err).find("does not exist") != std::string::npos);
  CHECK(run_cli("bench" + kSmall + " -o " + s("missing/out.json"), err) == 1);
  CHECK_FALSE(fs::exists(s("missing")));
  CHECK(run_cli("bench" + kSmall + " -o " + out + " --markdown " + s("plain") + "/t.md", err) == 1);
  CHECK_FALSE(fs::exists(out));

  // a scenario file with an unknown key
  std::ofstream(s("bad.json")) << R"({"scenes": 2, "sceens": 3})";
  CHECK(run_cli("bench --config " + s("bad.json") + " -o " + out, err) == 1);
  CHECK(read_text(err).find("sceens") != std::string::npos);
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("bench: a scenario file, overridden by flags", "[bench][cli]") {
  Scratch s("config");
  std::ofstream(s("scenario.json")) << R"({"policies": ["dar", "der"], "occluders": [3],
      "scenes": 5, "seed": 11, "horizons": [2], "generator": {"min_gap": 0.015}})";
  REQUIRE(run_cli("bench --config " + s("scenario.json") + " --scenes 2 -q -o " + s("r.json")) ==
          0);
  const Json r = read_json_file(s("r.json"));
  const Json& c = r["config"];
  CHECK(c["policies"] == Json({"dar", "der1", "der2"}));  // "der" -> der1, horizons add der2
  CHECK(c["scenes"] == 2);                                // the flag wins
  CHECK(c["seed"] == 11);
  CHECK(c["generator"]["min_gap"].get<double>() == 0.015);
  CHECK(r["rollouts"].size() == 6);
  CHECK(r["rollouts"][0]["scene_seed"].get<uint64_t>() == bench_scene_seed(11, 3, 0));
  // a result's config is itself a scenario file: rerunning it gives the same result
  std::ofstream(s("again.json")) << c.dump();
  REQUIRE(run_cli("bench --config " + s("again.json") + " -q -o " + s("r2.json")) == 0);
  CHECK(before_timing(s("r.json")) == before_timing(s("r2.json")));
}

TEST_CASE("bench: --resume keeps the finished rollouts and runs the rest", "[bench][cli]") {
  Scratch s("resume");
  REQUIRE(run_cli("bench" + kSmall + " -o " + s("full.json")) == 0);
  // a checkpoint that holds every other rollout
  Json partial = read_json_file(s("full.json"));
  Json kept = Json::array();
  for (size_t i = 0; i < partial["rollouts"].size(); i += 2) kept.push_back(partial["rollouts"][i]);
  partial["rollouts"] = kept;
  partial["complete"] = false;
  std::ofstream(s("run.json")) << partial.dump(2);
  REQUIRE(run_cli("bench" + kSmall + " --resume -o " + s("run.json")) == 0);
  CHECK(before_timing(s("run.json")) == before_timing(s("full.json")));
  const Json t = read_json_file(s("run.json"))["timing"];
  CHECK(t["rollouts_resumed"] == kept.size());
  CHECK(t["rollouts_run"] == 18 - kept.size());
  // another configuration does not resume (and leaves the file alone)
  const std::string before = read_text(s("run.json"));
  CHECK(run_cli("bench" + kSmall + " --seed 3 --resume -o " + s("run.json")) == 1);
  CHECK(read_text(s("run.json")) == before);
  // nothing to resume yet: starts from scratch
  REQUIRE(run_cli("bench" + kSmall + " --resume -o " + s("new.json")) == 0);
  CHECK(before_timing(s("new.json")) == before_timing(s("full.json")));
}

TEST_CASE("bench library: results do not depend on the thread count", "[bench]") {
  BenchConfig c;
  c.policies = {"gupta", "mdar", "der2"};
  c.occluders = {4};
  c.scenes = 3;
  c.seed = 5;
  BenchRunOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const BenchResult a = run_bench(c, one), b = run_bench(c, two);
  REQUIRE(a.rollouts.size() == 9);
  const Json ja = bench_result_json(a.config, a.rollouts, Json(), true);
  const Json jb = bench_result_json(b.config, b.rollouts, Json(), true);
  CHECK(ja.dump() == jb.dump());
  // every policy saw the same scenes (paired design)
  CHECK(a.rollouts[0].scene_seed == a.rollouts[3].scene_seed);
  CHECK(a.rollouts[0].scene_seed == a.rollouts[6].scene_seed);
}

TEST_CASE("bench library: checkpoints resume to the same result, with progress lines", "[bench]") {
  BenchConfig c;
  c.policies = {"scan", "dar"};
  c.occluders = {2, 4};
  c.scenes = 2;
  BenchRunOptions options;
  options.threads = 2;
  std::vector<Json> checkpoints;
  std::vector<std::string> lines;
  options.checkpoint_interval = 0;  // after every finished scene unit (both policies' rollouts)
  options.checkpoint = [&](const Json& partial) { checkpoints.push_back(partial); };
  options.progress_interval = 0;
  options.progress = [&](const std::string& line) { lines.push_back(line); };
  const BenchResult full = run_bench(c, options);
  REQUIRE(checkpoints.size() == 4);  // 2 occluder counts x 2 scenes
  REQUIRE(lines.size() == 9);        // one per rollout, and the final line
  CHECK(lines[0].find("1/8 rollouts") != std::string::npos);
  CHECK(lines[0].find("ETA") != std::string::npos);
  CHECK(lines[8].find("8/8 rollouts in") != std::string::npos);
  // checkpoint k holds exactly k + 1 finished units (and maybe a unit's first rollout)
  for (size_t k = 0; k < checkpoints.size(); ++k) {
    std::map<std::pair<int, int>, int> per_unit;
    for (const Json& r : checkpoints[k]["rollouts"]) ++per_unit[{r["occluders"], r["scene"]}];
    size_t finished = 0;
    for (const auto& u : per_unit) finished += u.second == 2;
    CHECK(finished == k + 1);
  }
  const Json& third = checkpoints[2];
  CHECK(third["complete"] == false);
  const size_t kept = third["rollouts"].size();
  REQUIRE(kept >= 6);

  BenchRunOptions resume;
  resume.resume = bench_rollouts_from_result(third, "checkpoint");
  const BenchResult resumed = run_bench(bench_config_from_result(third, "checkpoint"), resume);
  CHECK(resumed.timing["rollouts_resumed"] == kept);
  CHECK(resumed.timing["rollouts_run"] == 8 - kept);
  CHECK(bench_result_json(resumed.config, resumed.rollouts, Json(), true).dump() ==
        bench_result_json(full.config, full.rollouts, Json(), true).dump());

  // a positive interval: no checkpoint before that many seconds have passed
  checkpoints.clear();
  options.checkpoint_interval = 1e9;
  run_bench(c, options);
  CHECK(checkpoints.empty());
}

TEST_CASE("CI regression: the protocol's trace hashes match tests/baselines/ci_regression.json",
          "[bench][regression]") {
  const std::string root = LAXRAY_SOURCE_DIR;
  const std::string baseline_path = root + "/tests/baselines/ci_regression.json";
  if (!fs::exists(baseline_path))
    FAIL("no baseline: run scripts/update-baselines to create " << baseline_path);
  const Json baseline = read_json_file(baseline_path);
  // the whole protocol; its first scenes only in the sanitizer build (tests/ci_protocol.hpp)
  const BenchConfig config = test::ci_protocol();
  const BenchResult run = run_bench(config);
  const Json now = bench_result_json(run);

  const std::string advice =
      "\nIf the change is intended, run scripts/update-baselines (it gates the new baseline on "
      "success rates) and commit tests/baselines/ci_regression.json (.md).";
  Json c0 = baseline.at("config"), c1 = now.at("config");
  c0.erase("version");
  c1.erase("version");
  if (test::kCiSubset) c1["scenes"] = c0["scenes"];
  if (c0 != c1)
    FAIL("the CI protocol's configuration differs from the baseline's:\n  baseline "
         << c0.dump() << "\n  now      " << c1.dump() << advice);

  std::map<BenchTaskKey, Json> expected;
  for (const Json& r : baseline.at("rollouts")) expected[key_of(r)] = r;
  std::ostringstream diff;
  size_t differing = 0;
  for (const Json& r : now.at("rollouts")) {
    const BenchTaskKey key = key_of(r);
    auto it = expected.find(key);
    if (it == expected.end()) {
      diff << "  " << describe_rollout(key) << ": not in the baseline\n";
      ++differing;
      continue;
    }
    const Json& e = it->second;
    if (e.at("trace_hash") != r.at("trace_hash") || e.at("success") != r.at("success") ||
        e.at("steps") != r.at("steps")) {
      if (++differing <= 40)
        diff << "  " << describe_rollout(key) << ": trace " << e.at("trace_hash").get<std::string>()
             << " -> " << r.at("trace_hash").get<std::string>() << ", success " << e.at("success")
             << " -> " << r.at("success") << ", steps " << e.at("steps") << " -> " << r.at("steps")
             << "\n";
    }
  }
  // the cells too (a subset's cells are its own)
  if (!test::kCiSubset) {
    for (size_t i = 0; i < now.at("cells").size() && i < baseline.at("cells").size(); ++i) {
      const Json &e = baseline["cells"][i], &c = now["cells"][i];
      if (e != c)
        diff << "  cell " << c.at("policy").get<std::string>() << " / " << c.at("occluders")
             << " occluders: success " << e.at("success_rate") << " -> " << c.at("success_rate")
             << ", steps " << e.at("steps_mean") << " -> " << c.at("steps_mean") << "\n";
    }
    if (baseline.at("cells").size() != now.at("cells").size()) diff << "  cell count differs\n";
  }
  if (differing > 40) diff << "  ... " << differing - 40 << " more rollouts differ\n";
  if (!diff.str().empty())
    FAIL(differing << " of " << now.at("rollouts").size() << " rollouts differ from the baseline:\n"
                   << diff.str() << advice);
  const size_t expected_count =
      test::kCiSubset ? config.policies.size() * config.occluders.size() * test::kCiSubsetScenes
                      : baseline.at("rollouts").size();
  CHECK(now.at("rollouts").size() == expected_count);
}
