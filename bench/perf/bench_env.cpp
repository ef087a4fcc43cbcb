// Env throughput on Table I's scenes (scenarios/table1.json, the paper's rules): DAR's pushes,
// recorded once per scene, replayed through Env (reset, then observe + step per push), with
// incremental rendering on and off, interleaved in every iteration so that machine noise hits
// both alike. The policy's decisions are not timed: this is the simulator's side of a rollout.
#include <benchmark/benchmark.h>

#include <ctime>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "laxray/bench/bench.hpp"
#include "laxray/engine/env.hpp"
#include "laxray/io/json_util.hpp"

namespace {

using laxray::BenchConfig;

constexpr int kScenes = 12;  // per occluder count

double thread_cpu() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// a Table I scene and the pushes DAR makes on it
struct Replay {
  laxray::Scene scene;
  uint64_t key = 0;
  std::vector<laxray::PushAction> pushes;
};

const BenchConfig& table1() {
  static const BenchConfig cfg = [] {
    BenchConfig c;
    laxray::apply_bench_config_json(
        c, laxray::read_json_file(std::string(LAXRAY_SOURCE_DIR) + "/scenarios/table1.json"),
        "scenarios/table1.json");
    laxray::finalize_bench_config(c);
    return c;
  }();
  return cfg;
}

// the first kScenes Table I scenes with `occluders` and DAR's rollout on each (kept)
const std::vector<Replay>& replays(int occluders) {
  static std::map<int, std::vector<Replay>> cache;
  std::vector<Replay>& out = cache[occluders];
  if (!out.empty()) return out;
  const BenchConfig& cfg = table1();
  std::vector<std::shared_ptr<const laxray::SilhouetteCache>> caches;
  for (int s = 0; s < kScenes; ++s) {
    Replay r;
    r.key = laxray::bench_scene_seed(cfg.seed, occluders, s);
    r.scene = laxray::generate_bench_scene(cfg, occluders, r.key);
    const size_t c = laxray::bench_silhouette_cache(caches, r.scene, cfg.pose_grid);
    const laxray::RolloutResult rollout =
        laxray::run_bench_rollout(cfg, "dar", r.scene, r.key, caches[c], nullptr, false);
    for (const laxray::StepRecord& step : rollout.steps) r.pushes.push_back(step.action);
    out.push_back(std::move(r));
  }
  return out;
}

// seconds in reset and in observe + step over all replays; pushes replayed
struct ReplayTime {
  double reset = 0, steps = 0;
  long pushes = 0;
};

void replay_all(const std::vector<Replay>& rs, bool incremental, ReplayTime& t) {
  laxray::EnvConfig config;
  config.max_actions = table1().max_actions;
  config.reveal = table1().reveal;
  config.incremental_render = incremental;
  laxray::Env env(config);
  for (const Replay& r : rs) {
    const double t0 = thread_cpu();
    env.reset(r.scene, r.key);
    const double t1 = thread_cpu();
    for (const laxray::PushAction& push : r.pushes) {
      benchmark::DoNotOptimize(env.observe().depth.data());
      benchmark::DoNotOptimize(env.step(push).visible_fraction);
    }
    benchmark::DoNotOptimize(env.observe().depth.data());  // the last observation a policy sees
    t.reset += t1 - t0;
    t.steps += thread_cpu() - t1;
    t.pushes += static_cast<long>(r.pushes.size());
  }
}

// counters: env steps per second of thread time, for observe + step alone (`*_step/s`) and
// with each rollout's reset spread over its steps (`*_rollout/s`); speedup = full / incremental
// step time
void BM_EnvDarReplay(benchmark::State& state) {
  const std::vector<Replay>& rs = replays(static_cast<int>(state.range(0)));
  ReplayTime inc, full;
  for (auto _ : state) {
    replay_all(rs, true, inc);
    replay_all(rs, false, full);
  }
  const auto rate = [](long n, double s) { return s > 0 ? static_cast<double>(n) / s : 0.0; };
  state.counters["incremental_step/s"] = rate(inc.pushes, inc.steps);
  state.counters["full_step/s"] = rate(full.pushes, full.steps);
  state.counters["incremental_rollout/s"] = rate(inc.pushes, inc.steps + inc.reset);
  state.counters["full_rollout/s"] = rate(full.pushes, full.steps + full.reset);
  state.counters["speedup"] = inc.steps > 0 ? full.steps / inc.steps : 0;
  state.counters["reset_ms"] =
      inc.pushes > 0 ? 1e3 * inc.reset / (state.iterations() * kScenes) : 0;
  state.counters["pushes"] = static_cast<double>(inc.pushes) / state.iterations();
}
BENCHMARK(BM_EnvDarReplay)
    ->ArgName("occluders")
    ->DenseRange(2, 8, 2)
    ->Unit(benchmark::kMillisecond);

}  // namespace
