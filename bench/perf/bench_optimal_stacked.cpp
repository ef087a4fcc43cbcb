// The optimum's search on stacked scenes (plan_optimal_stacked, privileged/optimal.hpp), Google
// Benchmark, one thread: one iteration plans every one of the first kScenes scenes of the stacked
// protocol (scenarios/stacked.json, seed 0) at one occluder count; time and counters are per plan
// (states kept, expansions, visibility tests, actions of the plan found, share of plans at the
// state bound). Results: results/bench_optimal.md, "Stacked scenes".
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "laxray/bench/bench.hpp"
#include "laxray/io/json_util.hpp"
#include "laxray/privileged/optimal.hpp"

namespace {

constexpr int kScenes = 8;

laxray::BenchConfig stacked_config() {
  laxray::BenchConfig config;
  const std::string path = std::string(LAXRAY_SOURCE_DIR) + "/scenarios/stacked.json";
  laxray::apply_bench_config_json(config, laxray::read_json_file(path), path);
  laxray::finalize_bench_config(config);
  return config;
}

void BM_OptimalStackedPlan(benchmark::State& state) {
  const int occluders = static_cast<int>(state.range(0));
  const laxray::BenchConfig config = stacked_config();
  const laxray::OptimalOptions options = laxray::optimal_options(config);
  std::vector<laxray::Scene> scenes;
  for (int k = 0; k < kScenes; ++k)
    scenes.push_back(laxray::generate_bench_scene(
        config, occluders, laxray::bench_scene_seed(config.seed, occluders, k)));
  double plans = 0, states = 0, expansions = 0, tests = 0, actions = 0, bound = 0;
  for (auto _ : state)
    for (const laxray::Scene& scene : scenes) {
      const laxray::OptimalResult r =
          laxray::plan_optimal(scene, config.max_actions, config.reveal, options);
      plans += 1;
      states += static_cast<double>(r.states);
      expansions += static_cast<double>(r.expansions);
      tests += static_cast<double>(r.visibility_tests);
      actions += static_cast<double>(r.plan.size());
      bound +=
          r.status == laxray::OptimalStatus::kBound || r.status == laxray::OptimalStatus::kLimit;
    }
  using C = benchmark::Counter;
  state.counters["plans"] = plans;
  state.counters["states"] = states / plans;
  state.counters["expansions"] = expansions / plans;
  state.counters["vis_tests"] = tests / plans;
  state.counters["actions"] = actions / plans;
  state.counters["at_bound"] = bound / plans;
  state.counters["s_per_plan"] = C(plans, C::kIsRate | C::kInvert);
}
BENCHMARK(BM_OptimalStackedPlan)
    ->Arg(5)
    ->Arg(8)
    ->Arg(11)
    ->Arg(15)
    ->ArgName("occluders")
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

}  // namespace
