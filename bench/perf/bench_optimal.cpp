// The optimum's search (privileged/optimal.hpp), Google Benchmark, one thread: plan_optimal on the
// first scenes of the Table I protocol (seed 0), per occluder count, cycling through kScenes of
// them; counters: states kept, expansions (one full render each) and visibility tests (target
// rectangle re-traces) per plan. Results: results/bench_optimal.md.
#include <benchmark/benchmark.h>

#include <vector>

#include "laxray/bench/bench.hpp"
#include "laxray/privileged/optimal.hpp"

namespace {

constexpr int kScenes = 6;

void BM_OptimalPlan(benchmark::State& state) {
  const int occluders = static_cast<int>(state.range(0));
  const laxray::BenchConfig config;
  std::vector<laxray::Scene> scenes;
  for (int k = 0; k < kScenes; ++k)
    scenes.push_back(
        laxray::generate_bench_scene(config, occluders, laxray::bench_scene_seed(0, occluders, k)));
  size_t i = 0;
  double states = 0, expansions = 0, tests = 0, pushes = 0;
  for (auto _ : state) {
    const laxray::OptimalResult r =
        laxray::plan_optimal(scenes[i++ % scenes.size()], config.max_actions, config.reveal);
    states += static_cast<double>(r.states);
    expansions += static_cast<double>(r.expansions);
    tests += static_cast<double>(r.visibility_tests);
    pushes += static_cast<double>(r.plan.size());
  }
  using C = benchmark::Counter;
  state.counters["states"] = C(states, C::kAvgIterations);
  state.counters["expansions"] = C(expansions, C::kAvgIterations);
  state.counters["vis_tests"] = C(tests, C::kAvgIterations);
  state.counters["pushes"] = C(pushes, C::kAvgIterations);
}
BENCHMARK(BM_OptimalPlan)->DenseRange(2, 8, 2)->ArgName("occluders")->Unit(benchmark::kMillisecond);

}  // namespace
