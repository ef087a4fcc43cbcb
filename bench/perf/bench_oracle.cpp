// Occupancy oracle benchmarks (Google Benchmark, one thread): the fast exact oracle
// (compute_occupancy: validation, per-pose consistency and the distribution) per observation,
// against the occluder count and the pose-grid size, and next to the reference oracle (one
// full render per pose) in the same run. BM_OracleReference reports the ratio as the counter
// `speedup` (reference time / fast time on the very same observations). Results:
// results/bench_oracle.md.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <ctime>
#include <map>
#include <memory>
#include <vector>

#include "laxray/privileged/reference_oracle.hpp"
#include "laxray/engine/generator.hpp"
#include "laxray/engine/observe.hpp"
#include "laxray/engine/renderer.hpp"
#include "laxray/perception/occupancy.hpp"

namespace {

using laxray::Observation;
using laxray::PoseGrid;
using laxray::Scene;
using laxray::SilhouetteCache;

constexpr int kScenesPerCount = 8;  // observations cycled through per benchmark

// the default generator (target fully hidden) up to 10 occluders; 20 do not fit with a hidden
// target, so the occlusion requirement is dropped (the target may be partly seen)
laxray::GeneratorConfig config_for(int occluders) {
  laxray::GeneratorConfig c;
  c.occluders = occluders;
  if (occluders > 10) c.max_visible_fraction = 1.0;
  return c;
}

struct Case {
  std::vector<Scene> scenes;
  std::vector<Observation> observations;
};

// kScenesPerCount generated scenes and their observations per occluder count, kept for the
// process
const Case& case_for(int occluders) {
  static std::map<int, std::unique_ptr<Case>> cases;
  auto& c = cases[occluders];
  if (!c) {
    c = std::make_unique<Case>();
    for (int k = 0; k < kScenesPerCount; ++k) {
      c->scenes.push_back(laxray::generate_scene(config_for(occluders), 1000 + k));
      const Scene& s = c->scenes.back();
      laxray::Renderer r(s.model);
      r.set_state(s.state);
      laxray::Frame f;
      r.render(f);
      c->observations.push_back(laxray::make_observation(s.model, f));
    }
  }
  return *c;
}

// one silhouette cache per grid (every scene shares camera, shelf and target)
const SilhouetteCache& cache_for(const PoseGrid& g) {
  static std::map<std::array<int, 3>, std::unique_ptr<SilhouetteCache>> caches;
  auto& c = caches[{g.nx, g.nz, g.nrot}];
  if (!c) {
    const Observation& o = case_for(8).observations[0];
    c = std::make_unique<SilhouetteCache>(o.camera, o.shelf, o.target, g);
  }
  return *c;
}

double mean_consistent(const Case& c, const SilhouetteCache& cache) {
  double sum = 0;
  for (const Observation& o : c.observations)
    sum += laxray::compute_occupancy(o, cache).consistent_poses;
  return sum / c.observations.size();
}

double thread_seconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

// the fast oracle against the occluder count (default 17 x 22 x 8 grid)
void BM_OracleFast(benchmark::State& state) {
  const Case& c = case_for(static_cast<int>(state.range(0)));
  const SilhouetteCache& cache = cache_for(PoseGrid{});
  size_t k = 0;
  for (auto _ : state) {
    const laxray::Occupancy occ = laxray::compute_occupancy(c.observations[k], cache);
    benchmark::DoNotOptimize(occ.entropy);
    k = (k + 1) % c.observations.size();
  }
  state.counters["consistent"] = mean_consistent(c, cache);
  state.counters["poses"] = cache.grid().size();
}
BENCHMARK(BM_OracleFast)
    ->Arg(2)
    ->Arg(4)
    ->Arg(6)
    ->Arg(8)
    ->Arg(10)
    ->Arg(20)
    ->Unit(benchmark::kMicrosecond);

// the per-pose consistency test alone (no validation, no distribution)
void BM_OracleConsistentPoses(benchmark::State& state) {
  const Case& c = case_for(static_cast<int>(state.range(0)));
  const SilhouetteCache& cache = cache_for(PoseGrid{});
  size_t k = 0;
  for (auto _ : state) {
    const std::vector<uint8_t> ok = laxray::consistent_poses(c.observations[k], cache);
    benchmark::DoNotOptimize(ok.data());
    k = (k + 1) % c.observations.size();
  }
}
BENCHMARK(BM_OracleConsistentPoses)->Arg(2)->Arg(8)->Arg(20)->Unit(benchmark::kMicrosecond);

// the distribution step alone, from the consistent poses of an observation
void BM_OracleDistribution(benchmark::State& state) {
  const Case& c = case_for(8);
  const SilhouetteCache& cache = cache_for(PoseGrid{});
  const std::vector<uint8_t> ok = laxray::consistent_poses(c.observations[0], cache);
  for (auto _ : state) {
    const laxray::Occupancy occ = laxray::occupancy_from_poses(cache, ok);
    benchmark::DoNotOptimize(occ.entropy);
  }
}
BENCHMARK(BM_OracleDistribution)->Unit(benchmark::kMicrosecond);

// validate_observation alone (part of compute_occupancy)
void BM_ValidateObservation(benchmark::State& state) {
  const Observation& o = case_for(8).observations[0];
  for (auto _ : state) {
    laxray::validate_observation(o);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_ValidateObservation)->Unit(benchmark::kMicrosecond);

// the fast oracle against the grid size, 8 occluders: nx x nz x nrot = arg0 x arg1 x arg2
void BM_OracleGrid(benchmark::State& state) {
  const Case& c = case_for(8);
  const PoseGrid g{static_cast<int>(state.range(0)), static_cast<int>(state.range(1)),
                   static_cast<int>(state.range(2))};
  const SilhouetteCache& cache = cache_for(g);
  size_t k = 0;
  for (auto _ : state) {
    const laxray::Occupancy occ = laxray::compute_occupancy(c.observations[k], cache);
    benchmark::DoNotOptimize(occ.entropy);
    k = (k + 1) % c.observations.size();
  }
  state.counters["consistent"] = mean_consistent(c, cache);
  state.counters["poses"] = g.nx * g.nz * g.nrot;
  state.counters["time_per_pose"] = benchmark::Counter(
      static_cast<double>(g.nx * g.nz * g.nrot),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_OracleGrid)
    ->Args({9, 11, 4})
    ->Args({17, 22, 8})
    ->Args({34, 44, 16})
    ->Unit(benchmark::kMicrosecond);

// building the silhouette cache (once per camera, shelf, target and grid)
void BM_SilhouetteCacheBuild(benchmark::State& state) {
  const Observation& o = case_for(8).observations[0];
  for (auto _ : state) {
    SilhouetteCache cache(o.camera, o.shelf, o.target, PoseGrid{});
    benchmark::DoNotOptimize(&cache);
  }
}
BENCHMARK(BM_SilhouetteCacheBuild)->Unit(benchmark::kMillisecond);

// The reference oracle (one render per grid pose) per observation, on the same observations as
// BM_OracleFast; after the timed loop the fast oracle runs on the same observations and the
// ratio of the mean times is reported as `speedup` (with `fast_us` and `ref_ms`). Both are
// timed in thread CPU time, so that other processes on the machine do not skew the ratio.
void BM_OracleReference(benchmark::State& state) {
  const Case& c = case_for(static_cast<int>(state.range(0)));
  const SilhouetteCache& cache = cache_for(PoseGrid{});
  size_t k = 0, runs = 0;
  double ref_seconds = 0;
  for (auto _ : state) {
    const double t0 = thread_seconds();
    const laxray::Occupancy occ =
        laxray::occupancy_from_poses(cache, laxray::reference_consistent_poses(c.scenes[k], cache));
    ref_seconds += thread_seconds() - t0;
    benchmark::DoNotOptimize(occ.entropy);
    k = (k + 1) % c.scenes.size();
    ++runs;
  }
  // the fast oracle on the observations the reference saw, many repetitions each
  constexpr int kReps = 200;
  double fast_seconds = 0;
  size_t fast_runs = 0;
  for (size_t j = 0; j < std::min(runs, c.scenes.size()); ++j) {
    const double t0 = thread_seconds();
    for (int r = 0; r < kReps; ++r) {
      const laxray::Occupancy occ = laxray::compute_occupancy(c.observations[j], cache);
      benchmark::DoNotOptimize(occ.entropy);
    }
    fast_seconds += thread_seconds() - t0;
    fast_runs += kReps;
  }
  // mean over the same observations: weight each observation as often as the reference saw it
  // (runs <= scenes here, so each once)
  const double ref_mean = ref_seconds / runs, fast_mean = fast_seconds / fast_runs;
  state.counters["ref_ms"] = 1e3 * ref_mean;
  state.counters["fast_us"] = 1e6 * fast_mean;
  state.counters["speedup"] = ref_mean / fast_mean;
}
BENCHMARK(BM_OracleReference)
    ->Arg(2)
    ->Arg(8)
    ->Arg(20)
    ->Iterations(4)
    ->Unit(benchmark::kMillisecond);

}  // namespace
